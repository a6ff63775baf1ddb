// navsat_transform_node: robot_localization's GNSS node (runtime/NavSatTransform) on the graph.
// In: /imu (sensor_msgs/Imu, earth-referenced), /gps/fix (NavSatFix), /odometry/filtered. Out:
// /odometry/gps (the fixes in the world frame, for a filter's pose input), /gps/filtered
// (publish_filtered_gps), and with broadcast_cartesian_transform (robot_localization's
// broadcast_utm_transform) the world -> utm (or local_enu) transform on /tf_static.
#include <cstdio>
#include <mutex>

#include "ndtloc/runtime/fusion_messages.hpp"
#include "ndtloc/runtime/fusion_session.hpp"
#include "ndtloc/runtime/navsat_transform.hpp"
#include "ndtloc/runtime/node_main.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/static_transforms.hpp"
#include "ndtloc/transport/transform_listener.hpp"

namespace {

using namespace ndtloc;

void run(const runtime::RosParameters& p, transport::Participant& participant) {
  runtime::NavSatOptions o;
  o.magnetic_declination_radians = p.number("magnetic_declination_radians", 0.0);
  o.yaw_offset = p.number("yaw_offset", 0.0);
  o.zero_altitude = p.flag("zero_altitude", false);
  o.use_odometry_yaw = p.flag("use_odometry_yaw", false);
  o.use_local_cartesian = p.flag("use_local_cartesian", false);
  o.wait_for_datum = p.flag("wait_for_datum", false);
  o.align_by_track = p.flag("align_by_track", false);
  o.track_min_extent_m = p.number("track_min_extent_m", o.track_min_extent_m);
  if (const auto d = p.numbers("datum", {}, 0); !d.empty()) {
    if (d.size() != 3) throw std::runtime_error("datum is [latitude, longitude, heading] (degrees, degrees, radians)");
    o.datum = std::array<double, 3>{d[0], d[1], d[2]};
    o.wait_for_datum = false;
  }
  const bool publish_filtered = p.flag("publish_filtered_gps", false);
  const bool broadcast = p.flag("broadcast_cartesian_transform", p.flag("broadcast_utm_transform", false));
  const bool as_parent = p.flag("broadcast_cartesian_transform_as_parent_frame",
                                p.flag("broadcast_utm_transform_as_parent_frame", false));
  const double frequency = p.number("frequency", 10.0);
  const std::string base_frame = p.text("base_link_frame", "base_link");

  transport::TransformListener tf(participant);
  std::mutex mutex;
  runtime::NavSatTransform navsat(o);
  bool have_frames = false;
  std::string world_frame = o.world_frame;
  auto gps_writer = participant.writer<nav_msgs::msg::Odometry>("/odometry/gps", transport::Qos::system_default());
  transport::Writer<sensor_msgs::msg::NavSatFix> filtered_writer;
  if (publish_filtered) filtered_writer = participant.writer<sensor_msgs::msg::NavSatFix>("/gps/filtered", transport::Qos::system_default());
  const auto mount = [&](const std::string& frame) {
    if (frame == base_frame) return Eigen::Isometry3d::Identity();
    return tf.lookup(base_frame, frame, 0).value_or(Eigen::Isometry3d::Identity());
  };
  const transport::Qos input_qos{transport::Reliability::BestEffort, transport::Durability::Volatile, 10};
  auto imu_reader = participant.reader<sensor_msgs::msg::Imu>("/imu", input_qos, [&](const sensor_msgs::msg::Imu& m, const auto&) {
    const auto imu = runtime::detail::from_dds(m);
    const Eigen::Isometry3d base_from_imu = mount(runtime::tf_frame(imu.header.frame_id, base_frame));
    std::lock_guard lock(mutex);
    navsat.add_imu(imu, base_from_imu);
  });
  auto odom_reader = participant.reader<nav_msgs::msg::Odometry>(
      "/odometry/filtered", input_qos, [&](const nav_msgs::msg::Odometry& m, const auto&) {
        const auto odom = runtime::detail::from_dds(m);
        std::lock_guard lock(mutex);
        navsat.add_odometry(odom);
        if (!have_frames) {
          // The world frame is the filtered odometry's: fixes come out in it.
          world_frame = runtime::tf_frame(odom.header.frame_id, world_frame);
          have_frames = true;
        }
      });
  nav_msgs::msg::Odometry out;
  auto fix_reader = participant.reader<sensor_msgs::msg::NavSatFix>(
      "/gps/fix", input_qos, [&](const sensor_msgs::msg::NavSatFix& m, const auto&) {
        const auto fix = runtime::detail::from_dds(m);
        const Eigen::Isometry3d base_from_gps = mount(runtime::tf_frame(fix.header.frame_id, base_frame));
        std::lock_guard lock(mutex);
        if (auto odom = navsat.add_fix(fix, base_from_gps)) {
          odom->header.frame_id = world_frame;
          odom->child_frame_id = base_frame;
          runtime::detail::to_dds(*odom, out);
          gps_writer.write(out);
        }
      });
  std::optional<transport::StaticTransformBroadcaster> broadcaster;
  if (broadcast) broadcaster.emplace(participant);
  bool broadcasted = false;
  sensor_msgs::msg::NavSatFix filtered_message;
  while (!runtime::stop_requested()) {
    runtime::spin(1.0 / std::max(frequency, 0.1));
    std::lock_guard lock(mutex);
    if (broadcaster && !broadcasted) {
      if (const auto t = navsat.world_from_cartesian()) {
        const std::string cartesian = navsat.cartesian_frame();
        broadcaster->send(as_parent ? transport::to_transform_stamped(t->inverse(), 0, cartesian, world_frame)
                                    : transport::to_transform_stamped(*t, 0, world_frame, cartesian));
        broadcasted = true;
      }
    }
    if (publish_filtered)
      if (const auto f = navsat.filtered_fix()) {
        runtime::detail::to_dds(*f, filtered_message);
        filtered_writer.write(filtered_message);
      }
  }
  const auto& c = navsat.counters();
  std::fprintf(stderr, "navsat_transform_node: fixes used %llu, not a fix %llu, not finite %llu, before the transform %llu\n",
               static_cast<unsigned long long>(c.used), static_cast<unsigned long long>(c.no_fix),
               static_cast<unsigned long long>(c.not_finite), static_cast<unsigned long long>(c.before_transform));
}

}  // namespace

int main(int argc, char** argv) {
  return runtime::node_main(argc, argv, "navsat_transform_node", "robot_localization's navsat_transform (ndtloc)", run,
                            [](const std::string& file) {
                              const auto nodes = runtime::RosParameters::nodes(file);
                              for (const auto& n : nodes)
                                if (n.find("navsat") != std::string::npos) return n;
                              return nodes.empty() ? std::string() : nodes.front();
                            });
}
