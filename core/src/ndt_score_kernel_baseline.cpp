// The NDT score leaf for baseline (flags in core/CMakeLists.txt).
#define NDTLOC_KERNEL_NAMESPACE kernel_baseline
#include "ndt_score_kernel.inl"
