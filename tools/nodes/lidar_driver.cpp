// lidar_driver: a sensor (pcap replay paced by its capture stamps, or live UDP) through the native
// drivers -> /lidar_points (PointCloud2 in the sensor frame: x, y, z and a per-point "time", seconds
// before the header stamp, which is the scan's last firing). With odometry_csv it also replays the
// wheel odometry on /odom (nav_msgs/Odometry), each sample sent a little before the scans it covers,
// as a real odometry stream would have arrived by then; with publish_odom_tf, odom -> base_link
// dead-reckoned from it on /tf too, as a wheel-odometry node does (REP-105). With loop: true a
// capture plays again from its start when it ends (its stamps go back, as a looping recording's).
#include <cstdio>

#include "ndtloc/core/odometry.hpp"
#include "ndtloc/runtime/qos.hpp"
#include "ndtloc/runtime/node_main.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/runtime/packet_source.hpp"
#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace {

using namespace ndtloc;

void run(const runtime::RosParameters& p, transport::Participant& participant) {
  runtime::ScanDecoderOptions d;
  d.sensor = p.text("sensor", "auto");
  d.metadata = p.path("metadata");
  d.calibration = p.path("calibration");
  d.cut_azimuth = p.number("cut_azimuth", 0.0);
  runtime::ScanDecoder decoder(d);
  const std::string pcap_path = p.path("pcap");
  const double speed = p.number("speed", 1.0), duration = p.number("duration", 0.0);
  const std::string frame = p.text("frame_id", decoder.ouster() ? "os_sensor" : "velodyne");
  const transport::Qos qos = runtime::scan_qos(p.flag("reliable", false));
  auto writer = participant.writer<sensor_msgs::msg::PointCloud2>(p.text("output_topic", "/lidar_points"), qos);
  std::vector<OdometrySample> odometry;
  if (const std::string o = p.path("odometry_csv"); !o.empty()) odometry = io::read_odometry_samples(o);
  auto odom_writer = odometry.empty() ? transport::Writer<nav_msgs::msg::Odometry>{}
                                      : participant.writer<nav_msgs::msg::Odometry>("/odom", transport::Qos::odometry());
  const double lead = p.number("odometry_lead_s", 0.05);
  const bool odom_tf = p.flag("publish_odom_tf", false);
  const std::string odom_frame = p.text("odom_frame", "odom"), base_frame = p.text("base_frame", "base_link");
  auto tf_writer = odom_tf ? participant.writer<tf2_msgs::msg::TFMessage>("/tf", transport::Qos::tf())
                           : transport::Writer<tf2_msgs::msg::TFMessage>{};
  Eigen::Isometry3d odom_from_base = Eigen::Isometry3d::Identity();
  // A replay can wait for its subscribers to match before data flows (none of it is then lost to
  // discovery): this many readers of the clouds, and of the odometry.
  writer.wait_for_readers(static_cast<std::size_t>(p.integer("wait_for_subscribers", 0)), std::chrono::seconds(10));
  if (odom_writer)
    odom_writer.wait_for_readers(static_cast<std::size_t>(p.integer("wait_for_odometry_subscribers", 0)),
                                 std::chrono::seconds(10));
  std::size_t next_odometry = 0, scans = 0;
  double first_end = -1;
  constexpr double kLooped = 1.0;  // s: the capture's time went back this far, it played again from its start
  auto publish_odometry_until = [&](double t) {
    // The capture looped: its odometry from the start again, from where the car is.
    if (next_odometry > 0 && t < odometry[next_odometry - 1].t - kLooped) next_odometry = 0;
    for (; next_odometry < odometry.size() && odometry[next_odometry].t <= t; ++next_odometry) {
      nav_msgs::msg::Odometry m;
      const auto& s = odometry[next_odometry];
      m.header().stamp(transport::to_time(runtime::to_ns(s.t)));
      if (next_odometry > 0) odom_from_base = odom_from_base * motion_between(odometry[next_odometry - 1], s);
      m.header().frame_id(odom_frame);
      m.child_frame_id(base_frame);
      m.pose().pose(transport::to_pose(odom_from_base));
      m.twist().twist().linear().x(s.speed);
      m.twist().twist().angular().z(s.yaw_rate);
      odom_writer.write(m);
      if (odom_tf) {
        tf2_msgs::msg::TFMessage tf;
        tf.transforms().push_back(transport::to_transform_stamped(odom_from_base, runtime::to_ns(s.t), odom_frame, base_frame));
        tf_writer.write(tf);
      }
    }
  };
  // `now`: the capture's time at the packet that completed the scan.
  auto publish = [&](const runtime::SensorScan& s, double now) {
    if (first_end < 0) first_end = s.end;
    // A rotation ended by the clock going back (the capture looped) is the old loop's last: its
    // odometry went out with its packets, and the odometry has started again from the capture's
    // start - asked for up to its end now, all of the old loop's would go out again in a burst.
    if (s.end < now + kLooped) publish_odometry_until(s.end + lead);
    std_msgs::msg::Header h;
    h.stamp(transport::to_time(runtime::to_ns(s.end)));
    h.frame_id(frame);
    writer.write(transport::to_point_cloud2(runtime::cloud_of_scan(s), h));
    ++scans;
  };
  std::vector<runtime::SensorScan> done;
  auto past_duration = [&] { return duration > 0 && first_end >= 0 && !done.empty() && done.back().end - first_end > duration; };
  runtime::PacketSourceOptions source;
  source.pcap = pcap_path, source.speed = speed, source.loop = p.flag("loop", false);
  source.port = pcap_path.empty() ? static_cast<std::uint16_t>(p.integer("port", decoder.lidar_port())) : decoder.lidar_port();
  runtime::read_packets(source, [] { return runtime::stop_requested().load(); }, [&](std::span<const std::byte> payload, std::int64_t ns) {
    publish_odometry_until(runtime::from_ns(ns) + lead);
    done.clear();
    decoder.add(payload, ns, done);
    if (past_duration()) return false;
    for (const auto& s : done) publish(s, runtime::from_ns(ns));
    return true;
  });
  std::fprintf(stderr, "lidar_driver: %zu scans published on %s from %llu packets\n", scans,
               p.text("output_topic", "/lidar_points").c_str(), static_cast<unsigned long long>(decoder.packets()));
  for (const auto& [reason, n] : decoder.skipped())
    std::fprintf(stderr, "lidar_driver: skipped %llu packets: %s\n", static_cast<unsigned long long>(n), reason.c_str());
  runtime::spin(p.number("linger_s", 1.0));  // reliable odometry and the last scans drain
}

}  // namespace

int main(int argc, char** argv) {
  return ndtloc::runtime::node_main(argc, argv, "lidar_driver", "pcap replay or live UDP -> /lidar_points", run);
}
