// A Velodyne (VLP-16, VLP-32C, HDL-32E) driven through a World: every laser fired at its own time
// (the decoder's timing table) from the sensor pose at that time (true motion skew), at the model's
// beam angles and rotation rate, and the returns packed into the sensor's own data packets.
#pragma once

#include <cstdint>
#include <functional>

#include <Eigen/Geometry>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/sim/velodyne_encoder.hpp"
#include "ndtloc/sim/raycast.hpp"

namespace ndtloc::sim {

struct VelodyneSimOptions {
  drivers::VelodyneModel model = drivers::VelodyneModel::VLP32C;
  double rpm = 600;
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  double max_range = 100;     // metres
  double range_noise = 0.0;   // metres, standard deviation
  double dropout = 0.0;       // probability that a return is lost
  double beam_divergence = 0.0;  // radians, full angle: mixed pixels at depth edges (0: none)
  std::uint64_t seed = 1;
};

// Fires from t0 to t1 (seconds, within `base`, the base_link trajectory in the map) and calls
// `on_packet(packet, capture_time_ns)` for each packet, in order. Deterministic for a seed; runs
// on all cores (results do not depend on their number). Throws std::invalid_argument when the
// trajectory does not cover [t0, t1].
void simulate_velodyne(const RayCaster& world, const Trajectory& base, const VelodyneSimOptions& options, double t0,
                       double t1, const std::function<void(const sim::VelodynePacket&, std::int64_t)>& on_packet);

}  // namespace ndtloc::sim
