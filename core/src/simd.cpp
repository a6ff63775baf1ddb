#include "ndtloc/core/simd.hpp"

namespace ndtloc {

std::string_view to_string(Simd simd) {
  switch (simd) {
    case Simd::Auto: return "auto";
    case Simd::Baseline: return "baseline";
    case Simd::Avx2: return "avx2";
    case Simd::Avx512: return "avx512";
  }
  return "?";
}

std::optional<Simd> parse_simd(std::string_view name) {
  for (Simd s : {Simd::Auto, Simd::Baseline, Simd::Avx2, Simd::Avx512})
    if (name == to_string(s)) return s;
  return std::nullopt;
}

Simd simd_supported() {
#if defined(NDTLOC_X86_KERNELS)
  // libgcc's CPU check also asks the OS (XGETBV) whether it saves the YMM/ZMM state.
  static const Simd best = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return Simd::Avx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Simd::Avx2;
    return Simd::Baseline;
  }();
  return best;
#else
  return Simd::Baseline;
#endif
}

Simd resolve_simd(Simd requested) {
  const Simd best = simd_supported();
  if (requested == Simd::Auto || static_cast<int>(requested) > static_cast<int>(best)) return best;
  return requested;
}

}  // namespace ndtloc
