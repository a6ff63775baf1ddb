#include "ndtloc/sim/gnss.hpp"

#include <cmath>
#include <random>

namespace ndtloc::sim {

std::vector<GnssSample> simulate_gnss(const Trajectory& base, const GnssNoise& n, std::uint64_t seed) {
  std::vector<GnssSample> out;
  if (base.poses.size() < 2 || n.rate <= 0) return out;
  std::mt19937_64 rng(seed ^ 0x6E55ull);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double dt = 1.0 / n.rate, t0 = base.poses.front().t, t1 = base.poses.back().t;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero(), jump = Eigen::Vector3d::Zero();
  double jump_until = -1;
  for (std::int64_t i = 0;; ++i) {
    const double t = t0 + static_cast<double>(i) * dt;
    if (t > t1) break;
    const auto pose = pose_at(base, t, 1.0);
    if (!pose) continue;
    const double walk = n.bias_walk * std::sqrt(dt);
    bias += Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) * walk;
    GnssSample s;
    s.t = t;
    s.sigma_horizontal = n.sigma_horizontal, s.sigma_vertical = n.sigma_vertical;
    s.position = pose->translation() + bias +
                 Eigen::Vector3d(n.sigma_horizontal * gauss(rng), n.sigma_horizontal * gauss(rng), n.sigma_vertical * gauss(rng));
    if (n.multipath_per_minute > 0 && t >= jump_until && uniform(rng) < n.multipath_per_minute / 60.0 * dt) {
      const double a = 2 * M_PI * uniform(rng);
      jump = Eigen::Vector3d(std::cos(a), std::sin(a), 0) * n.multipath_m;
      jump_until = t + n.multipath_s;
    }
    if (t < jump_until) s.position += jump, s.multipath = true;
    if (n.outage_every_s > 0 && n.outage_s > 0 && std::fmod(t - t0, n.outage_every_s) >= n.outage_every_s - n.outage_s)
      s.status = -1;
    out.push_back(s);
  }
  return out;
}

}  // namespace ndtloc::sim
