// The NDT score leaf for avx2 (flags in core/CMakeLists.txt).
#define NDTLOC_KERNEL_NAMESPACE kernel_avx2
#include "ndt_score_kernel.inl"
