// The NDT score leaf for avx512 (flags in core/CMakeLists.txt).
#define NDTLOC_KERNEL_NAMESPACE kernel_avx512
#include "ndt_score_kernel.inl"
