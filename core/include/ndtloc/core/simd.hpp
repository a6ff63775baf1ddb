// Which instruction set the hot kernels (the NDT per-pair score terms) run on. The binary is built for
// baseline x86-64 and carries AVX2+FMA and AVX-512 copies of those kernels, chosen when they run: the
// best the CPU (and its OS) supports, or lower when asked. Results across levels agree to ~1e-15
// relative (FMA contraction rounds once where the baseline rounds twice); within a level they are
// bit-identical for any thread count.
#pragma once

#include <optional>
#include <string_view>

namespace ndtloc {

enum class Simd { Auto, Baseline, Avx2, Avx512 };

std::string_view to_string(Simd simd);                    // "auto", "baseline", "avx2", "avx512"
std::optional<Simd> parse_simd(std::string_view name);    // the inverse; nullopt for anything else
Simd simd_supported();                                    // the best level this CPU runs (never Auto)
Simd resolve_simd(Simd requested);                        // Auto -> supported; a level above it -> supported

}  // namespace ndtloc
