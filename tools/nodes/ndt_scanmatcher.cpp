// ndt_scanmatcher: /downsampled_pointcloud (base_link) + /map + /current_pose + /initialpose ->
// /localized_pose, /scan_matched_pointcloud, /tf (map -> base_link), /diagnostics and /ndt_status. The daemon's
// matching session (runtime/matcher_session.hpp) with the daemon's options and names, read from
// this node's ROS parameters; the clouds come deskewed and downsampled from the voxel_filter and are
// matched as they are. Matching runs on a thread of its own behind a bounded queue (the oldest scan
// is dropped under overload, counted); /map can be republished at any time (a restarted map loader):
// it is built off the matching thread and swapped in between scans. With `dynamic_map_loading`, the
// map comes instead from a differential map server (our pointcloud_map_loader or Autoware's): the
// cells within dynamic_map.radius_m of the vehicle, asked for again each dynamic_map.update_distance_m.
// With `ndt.mode: 2d` it matches a planar scanner's sensor_msgs/LaserScan (input_topic, default /scan)
// with the 2-D NDT in the slice map.z_min .. map.z_max of /map, the scanner's mount from /tf_static
// (base_link <- the scan's frame_id); the same pose, TF and status as in 3-D.
#include <cstdio>
#include <limits>

#include "ndtloc/runtime/laser_scan_subscription.hpp"
#include "ndtloc/runtime/map_service.hpp"
#include "ndtloc/runtime/qos.hpp"
#include "ndtloc/runtime/matcher_session.hpp"
#include "ndtloc/runtime/node_main.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/runtime/say_sparingly.hpp"
#include "ndtloc/runtime/scan_queue.hpp"
#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/transform_listener.hpp"

namespace {

using namespace ndtloc;
using Clock = std::chrono::steady_clock;

struct Scan {
  double stamp = 0;
  std::vector<Eigen::Vector3f> points;
  Clock::time_point received;
};

void run(const runtime::RosParameters& p, transport::Participant& participant) {
  runtime::SessionOptions o = runtime::read_session_options(p);
  o.localizer.filter.leaf = Eigen::Vector3d::Zero();  // downsampled by the voxel_filter
  o.localizer.deskew = false;                         // and deskewed there, when it has odometry
  // A planar scan comes in the scanner's frame: its mount from /tf_static.
  runtime::MatcherSession session(o, &participant, "ndt_scanmatcher", "", std::nullopt, o.planar_2d);
  session.listen_current_pose();
  const double max_rate = p.number("max_rate_hz", 0.0);  // loop-rate control: 0 = every scan
  const std::string input_topic = p.text("input_topic", o.planar_2d ? "/scan" : "/downsampled_pointcloud");

  // Under overload the oldest scan goes (counted). A replay that must lose nothing gives a longer
  // realtime.queue; the middleware's thread never waits here (it also delivers the odometry we wait for).
  runtime::BoundedQueue<Scan> queue(o.queue, true);
  std::atomic<std::uint64_t> dropped{0}, rejected{0};
  // The map: the cells around the vehicle from a differential map server, or /map whole.
  std::optional<runtime::DifferentialMapClient> dynamic_map;
  transport::Reader<sensor_msgs::msg::PointCloud2> map_reader;
  if (p.flag("dynamic_map_loading", false)) {
    runtime::DynamicMapOptions d;
    d.service = p.text("dynamic_map.service", d.service);
    d.radius_m = p.number("dynamic_map.radius_m", d.radius_m);
    d.update_distance_m = p.number("dynamic_map.update_distance_m", d.update_distance_m);
    d.timeout_s = p.number("dynamic_map.timeout_s", d.timeout_s);
    dynamic_map.emplace(participant, d, [&](PointCloud cells) {
      if (has_finite_point(cells)) session.offer_map(std::move(cells));
    });
    std::fprintf(stderr, "ndt_scanmatcher: the map from %s, %.0f m around the vehicle\n", d.service.c_str(), d.radius_m);
  } else {
    map_reader = participant.reader<sensor_msgs::msg::PointCloud2>(
        "/map", transport::Qos::latched(), [&](const sensor_msgs::msg::PointCloud2& m, const transport::ReceiveInfo&) {
          std::string error;
          auto cloud = transport::to_point_cloud(m, error);
          if (!cloud || !has_finite_point(*cloud)) {
            std::fprintf(stderr, "ndt_scanmatcher: ignored a /map without points%s%s\n", error.empty() ? "" : ": ", error.c_str());
            return;
          }
          session.offer_map(std::move(*cloud));  // built from its columns, not copied out
        });
  }
  // 2-D: each LaserScan's valid readings, in base_link by the mount /tf_static gives for its frame.
  std::optional<runtime::LaserScanSubscription> laser_scans;
  if (o.planar_2d)
    laser_scans.emplace(participant, input_topic, runtime::scan_qos(p.flag("reliable", false)), "ndt_scanmatcher",
                        [&](runtime::SensorScan&& scan, const std::string& frame) -> std::string {
                          std::string error;
                          const auto mount = session.transforms()->lookup(o.base_frame, frame, 0, &error);
                          if (!mount) return "no mount " + o.base_frame + " <- " + frame + " on /tf_static: " + error;
                          Scan s;
                          std::vector<float> dt;
                          runtime::to_base_frame(scan, *mount, 0, std::numeric_limits<double>::infinity(), s.points, dt);
                          s.stamp = scan.end;
                          s.received = Clock::now();
                          dropped += queue.push(std::move(s));
                          return "";
                        });
  transport::Reader<sensor_msgs::msg::PointCloud2> scan_reader;
  if (!o.planar_2d)
    scan_reader = participant.reader<sensor_msgs::msg::PointCloud2>(
      input_topic, runtime::scan_qos(p.flag("reliable", false)),
      [&](const sensor_msgs::msg::PointCloud2& m, const transport::ReceiveInfo&) {
        std::string error;
        const auto cloud = transport::to_point_cloud(m, error);
        Scan s;
        if (cloud) s.points = finite_points(*cloud);
        if (s.points.empty()) {
          ++rejected;
          std::fprintf(stderr, "ndt_scanmatcher: skipped a cloud: %s\n", error.empty() ? "no finite points" : error.c_str());
          return;
        }
        s.stamp = runtime::from_ns(transport::to_nanoseconds(m.header().stamp()));
        s.received = Clock::now();
        dropped += queue.push(std::move(s));
      });

  std::uint64_t sequence = 0;
  double last_processed = -1e300;
  std::fprintf(stderr, "ndt_scanmatcher: waiting for %s and %s\n", dynamic_map ? "the map's cells" : "/map", input_topic.c_str());
  // One scan's failure (a write that failed) is not the node's: counted, said sparingly.
  runtime::ScanFailures failures("ndt_scanmatcher");
  while (!runtime::stop_requested()) {
    auto scan = queue.pop(std::chrono::milliseconds(100));
    // The map around where the vehicle is (or is said to start, before the first scan).
    if (dynamic_map)
      if (const auto here = session.position()) dynamic_map->update(here->head<2>());
    if (!scan) continue;
    if (max_rate > 0 && scan->stamp - last_processed < 1.0 / max_rate - 1e-6) continue;
    try {
      const auto& r = session.process(sequence++, scan->stamp, scan->stamp, scan->points, {}, scan->received);
      if (r.skipped.empty()) last_processed = scan->stamp;
    } catch (const std::exception& e) {
      failures.record(scan->stamp, e.what());
    }
  }
  queue.close();
  const runtime::SessionStatistics& st = session.statistics();
  std::uint64_t skipped = rejected + (laser_scans ? laser_scans->rejected() : 0);
  for (const auto& [reason, n] : st.skipped) skipped += n;
  std::fprintf(stderr, "ndt_scanmatcher: %llu scans matched, %llu dropped (queue full), %llu skipped, %llu failed\n",
               static_cast<unsigned long long>(st.processed), static_cast<unsigned long long>(dropped.load()),
               static_cast<unsigned long long>(skipped), static_cast<unsigned long long>(failures.count()));
  if (dynamic_map) {
    const runtime::DynamicMapStatistics m = dynamic_map->statistics();
    std::fprintf(stderr, "ndt_scanmatcher: map service: %llu requests (%llu failed), %llu cells added, %llu removed, %zu held (%zu points), slowest %.0f ms\n",
                 static_cast<unsigned long long>(m.requests), static_cast<unsigned long long>(m.failed),
                 static_cast<unsigned long long>(m.cells_added), static_cast<unsigned long long>(m.cells_removed),
                 m.cells_held, m.points_held, m.max_request_ms);
  }
}

}  // namespace

int main(int argc, char** argv) {
  return ndtloc::runtime::node_main(argc, argv, "ndt_scanmatcher",
                                    "/downsampled_pointcloud + /map -> /localized_pose, /tf, /diagnostics", run);
}
