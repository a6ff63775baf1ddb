#include "ndtloc/sim/ouster_sim.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <tbb/parallel_for.h>

#include "measurement.hpp"
#include "ndtloc/sim/ouster_encoder.hpp"

namespace ndtloc::sim {

void simulate_ouster(const RayCaster& world, const Trajectory& base, const OusterSimOptions& o, double t0, double t1,
                     const std::function<void(std::span<const std::byte>, std::int64_t)>& on_packet) {
  if (base.poses.empty() || t0 < base.poses.front().t || t1 > base.poses.back().t || !(t1 > t0))
    throw std::invalid_argument("ouster simulation: the trajectory does not cover the drive");
  const drivers::OusterMetadata& m = o.metadata;
  sim::OusterEncoder encoder(m);
  const drivers::OusterDecoder lut(m);  // the rays are the decoder's, so a decode inverts this exactly
  const std::size_t h = m.pixels_per_column, w = m.columns_per_frame;
  const double column_s = 1.0 / (m.frame_rate_hz * static_cast<double>(w));
  const auto columns = static_cast<std::size_t>((t1 - t0) / column_s) / w * w;  // whole frames
  const detail::ReturnModel returns{o.max_range, o.range_noise, o.dropout, o.beam_divergence};
  // Columns are measured a batch of packets at a time, in parallel, and encoded in order.
  const std::size_t batch_columns = 4 * m.columns_per_packet;
  std::vector<std::uint32_t> range(batch_columns * h);
  std::vector<std::uint8_t> reflectivity(batch_columns * h);
  std::vector<std::uint16_t> signal(batch_columns * h), near_ir(batch_columns * h);
  for (std::size_t first = 0; first < columns; first += batch_columns) {
    const std::size_t count = std::min(batch_columns, columns - first);
    tbb::parallel_for(std::size_t{0}, count, [&](std::size_t i) {
      const std::size_t k = first + i, v = k % w;
      const double t = t0 + static_cast<double>(k) * column_s;
      const auto pose = pose_at(base, t, 1.0);
      for (std::size_t u = 0; u < h; ++u) {
        const std::size_t p = i * h + u;
        range[p] = 0, reflectivity[p] = 0, signal[p] = 0;
        near_ir[p] = 0;
        if (!pose) continue;
        const Eigen::Isometry3d sensor = *pose * o.base_from_sensor;
        const auto beam = lut.beam(u, v);
        const Eigen::Vector3d origin = sensor * Eigen::Vector3d(beam.origin[0], beam.origin[1], beam.origin[2]);
        const Eigen::Vector3d dir = sensor.linear() * Eigen::Vector3d(beam.direction[0], beam.direction[1], beam.direction[2]);
        const std::uint64_t key = detail::mix(o.seed ^ (std::uint64_t{k} << 8) ^ u);
        near_ir[p] = static_cast<std::uint16_t>(200 + detail::unit(key + 4) * 50);  // ambient light
        const auto r = detail::measure(world, origin, dir, returns, key, t - base.poses.front().t);
        if (!r || r->range <= 0) continue;
        range[p] = static_cast<std::uint32_t>(std::lround(r->range * 1000.0 + beam.range_offset_mm));
        reflectivity[p] = r->intensity;
        // Signal photons fall with the square of the range.
        signal[p] = static_cast<std::uint16_t>(std::min(65535.0, 4.0e4 * r->intensity / (1.0 + r->range * r->range)));
      }
    });
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t k = first + i, p = i * h;
      sim::OusterColumn c;
      const double t = t0 + static_cast<double>(k) * column_s;
      c.timestamp_ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
      c.measurement_id = static_cast<std::uint16_t>(k % w);
      c.frame_id = static_cast<std::uint16_t>(k / w);
      c.range_mm = std::span(range).subspan(p, h);
      c.reflectivity = std::span(reflectivity).subspan(p, h);
      c.signal = std::span(signal).subspan(p, h);
      c.near_ir = std::span(near_ir).subspan(p, h);
      if (const auto packet = encoder.add(c))  // sent once its last column is measured, plus stack latency
        on_packet(*packet, static_cast<std::int64_t>(std::llround((t + 100e-6) * 1e9)));
    }
  }
}

}  // namespace ndtloc::sim
