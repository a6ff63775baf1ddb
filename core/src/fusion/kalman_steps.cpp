#include "kalman_steps.hpp"

#include <algorithm>
#include <cmath>

namespace ndtloc::fusion::detail {

bool select(const Measurement& m, Selection& out) {
  out.size = 0;
  for (int i = 0; i < kStateSize; ++i)
    if (m.mask[i] && std::isfinite(m.z(i))) out.index[out.size++] = i;
  const int k = out.size;
  out.z.resize(k);
  out.R.resize(k, k);
  for (int a = 0; a < k; ++a) {
    out.z(a) = m.z(out.index[a]);
    for (int b = 0; b < k; ++b) out.R(a, b) = m.R(out.index[a], out.index[b]);
    if (!std::isfinite(out.R(a, a))) return false;
    out.R(a, a) = std::max(std::abs(out.R(a, a)), 1e-9);
  }
  return out.R.allFinite();
}

}  // namespace ndtloc::fusion::detail
