#include "ndtloc/sim/velodyne_sim.hpp"

#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "measurement.hpp"

namespace ndtloc::sim {
using detail::mix;

void simulate_velodyne(const RayCaster& world, const Trajectory& base, const VelodyneSimOptions& o, double t0, double t1,
                       const std::function<void(const sim::VelodynePacket&, std::int64_t)>& on_packet) {
  const auto calibration = drivers::default_velodyne_calibration(o.model);
  if (!calibration || o.model == drivers::VelodyneModel::HDL64E_S2 || o.model == drivers::VelodyneModel::HDL64E_S3 ||
      o.model == drivers::VelodyneModel::VLS128)
    throw std::invalid_argument("velodyne simulation: " + std::string(drivers::to_string(o.model)) + " is not simulated");
  if (base.poses.empty() || t0 < base.poses.front().t || t1 > base.poses.back().t || !(t1 > t0))
    throw std::invalid_argument("velodyne simulation: the trajectory does not cover the drive");
  const std::size_t lasers = calibration->lasers.size();
  sim::VelodyneEncoder encoder(o.model);
  const std::size_t per_packet = encoder.firings_per_packet();
  const double period_us = drivers::velodyne_firing_period_us(o.model);
  const double deg_per_us = o.rpm * 360.0 / 60.0 * 1e-6;
  const auto firings = static_cast<std::size_t>((t1 - t0) * 1e6 / period_us);
  const std::size_t packets = firings / per_packet;
  const detail::ReturnModel returns{o.max_range, o.range_noise, o.dropout, o.beam_divergence};
  // Firings are computed a batch of packets at a time, in parallel; packets are handed over in order.
  constexpr std::size_t kBatch = 64;
  std::vector<sim::VelodyneFiring> batch(kBatch * per_packet);
  for (std::size_t first = 0; first < packets; first += kBatch) {
    const std::size_t count = std::min(kBatch, packets - first);
    tbb::parallel_for(std::size_t{0}, count * per_packet, [&](std::size_t i) {
      const std::size_t k = first * per_packet + i;  // firing index since t0
      const double t_us = static_cast<double>(k) * period_us;
      sim::VelodyneFiring& f = batch[i];
      const double t = t0 + t_us * 1e-6;
      f.azimuth_deg = std::fmod(deg_per_us * t_us, 360.0);
      const double hour = std::floor(t / 3600.0) * 3600.0;
      f.top_of_hour_us = static_cast<std::uint32_t>(std::llround((t - hour) * 1e6));
      for (std::size_t j = 0; j < lasers; ++j) {
        const drivers::VelodyneLaser& l = calibration->lasers[j];
        const double delay = drivers::velodyne_laser_delay_us(o.model, j);
        const double tj = t + delay * 1e-6;
        // The sensor's pose when this laser fires, and its beam: azimuth (clockwise) less the laser's
        // rotation correction, in REP-103 axes (x forward, y left).
        const auto pose = pose_at(base, tj, 1.0);
        const std::uint64_t key = mix(o.seed ^ (std::uint64_t{k} << 8) ^ j);
        f.range[j] = 0, f.intensity[j] = 0;
        if (!pose) continue;
        const Eigen::Isometry3d sensor = *pose * o.base_from_sensor;
        const double alpha = (deg_per_us * (t_us + delay)) * M_PI / 180.0 - l.rotation;
        const Eigen::Vector3d beam(l.cos_vertical * std::cos(alpha), -l.cos_vertical * std::sin(alpha), l.sin_vertical);
        const double since_start = tj - base.poses.front().t;  // places the moving boxes
        if (const auto r = detail::measure(world, sensor.translation(), sensor.linear() * beam, returns, key, since_start)) {
          f.range[j] = r->range;
          f.intensity[j] = r->intensity;
        }
      }
    });
    for (std::size_t p = 0; p < count; ++p)
      for (std::size_t i = 0; i < per_packet; ++i)
        if (auto packet = encoder.add(batch[p * per_packet + i])) {
          // Captured when the packet's last firing is done, plus a little stack latency.
          const double last = t0 + (static_cast<double>((first + p + 1) * per_packet) * period_us + 100.0) * 1e-6;
          on_packet(*packet, static_cast<std::int64_t>(std::llround(last * 1e9)));
        }
  }
}

}  // namespace ndtloc::sim
