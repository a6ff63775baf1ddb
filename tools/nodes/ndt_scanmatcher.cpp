// ndt_scanmatcher: /downsampled_pointcloud (base_link) + /map + /current_pose + /initialpose ->
// /localized_pose, /scan_matched_pointcloud, /tf (map -> base_link) and /ndt_status. The same
// Localizer as the daemon: a wrong match is never reported as good. Matching runs on a thread of
// its own behind a queue of two scans (the oldest is dropped under overload, counted); the map can
// be republished at any time (a restarted map loader) and is swapped in between scans.
#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/odometry.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/pipeline/localization_publisher.hpp"
#include "ndtloc/pipeline/node_main.hpp"
#include "ndtloc/pipeline/run_config.hpp"
#include "ndtloc/pipeline/scan_queue.hpp"
#include "ndtloc/pipeline/sensor_scan.hpp"
#include "ndtloc/pipeline/stop_signal.hpp"
#include "ndtloc/pipeline/twist_subscription.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace {

using namespace ndtloc;
using Clock = std::chrono::steady_clock;

struct Scan {
  double stamp = 0;
  std::vector<Eigen::Vector3f> points;
  Clock::time_point received;
};

void run(const pipeline::RosParameters& p, transport::Participant& participant) {
  LocalizerOptions o;
  // Defaults are the engine's (and the daemon's): the same parameters give the same poses.
  o.ndt.step_size = p.number("step_size", o.ndt.step_size);
  o.ndt.trans_epsilon = p.number("trans_epsilon", o.ndt.trans_epsilon);
  o.ndt.max_iterations = p.integer("max_iterations", o.ndt.max_iterations);
  o.ndt.outlier_ratio = p.number("outlier_ratio", o.ndt.outlier_ratio);
  o.ndt.threads = p.integer("threads", 2);
  o.ndt.max_correction = 5.0;
  o.min_nvtl = p.number("min_nvtl", o.min_nvtl);
  o.max_jump = p.number("max_jump", o.max_jump);
  o.max_jump_deg = p.number("max_jump_deg", o.max_jump_deg);
  o.filter.leaf = Eigen::Vector3d::Constant(p.number("leaf_size", 1.0));  // matches the voxel_filter's
  o.filter.intensity = false;
  o.deskew = false;  // the clouds come deskewed (or not) from the voxel_filter
  Localizer localizer(o);
  NdtMapOptions mo;
  mo.resolution = p.number("resolution", 1.0);
  const std::string map_frame = p.text("map_frame", "map"), base_frame = p.text("base_frame", "base_link");
  const double max_rate = p.number("max_rate_hz", 0.0);  // loop-rate control: 0 = every scan
  Trajectory ground_truth;
  if (const std::string g = p.path("ground_truth"); !g.empty()) ground_truth = io::read_tum(g);
  std::optional<Eigen::Isometry3d> initial;
  if (const auto v = p.numbers("initial_pose", {}); !v.empty()) {
    if (v.size() != 6) throw std::runtime_error("initial_pose is [x, y, z, roll, pitch, yaw] (m, degrees)");
    initial = pose_from_vector(pipeline::pose_vector_from_degrees(v));
  }
  const std::string trajectory_out = p.path("trajectory_out");
  const std::string odometry_topic = p.text("odometry_topic", "");

  std::mutex mutex;  // guards pending_map, pending_pose
  const double odometry_wait_ms = p.number("odometry_wait_ms", 50.0);
  const transport::Qos scan_qos = p.flag("reliable", false) ? transport::Qos::lossless() : transport::Qos::sensor_data();
  std::optional<NdtMap> pending_map;
  std::optional<Eigen::Isometry3d> pending_pose;
  std::optional<pipeline::TwistSubscription> odometry;
  if (!odometry_topic.empty()) odometry.emplace(participant, odometry_topic);
  // Under overload the oldest scan goes (counted). A replay that must lose nothing gives a longer
  // queue_size; the middleware's thread never waits here (it also delivers the odometry we wait for).
  pipeline::BoundedQueue<Scan> queue(static_cast<std::size_t>(std::max(1, p.integer("queue_size", 2))), true);
  std::atomic<std::uint64_t> dropped{0}, rejected{0};
  std::atomic<bool> have_pose{false};

  // /map: the points are taken on the middleware's thread, the NDT map is built on a thread of its
  // own (seconds for a town) and swapped in between scans, so neither matching nor delivery waits.
  std::mutex map_mutex;
  std::condition_variable map_arrived;
  std::optional<std::vector<Eigen::Vector3f>> map_points;
  std::atomic<bool> building_stop{false};
  std::thread builder([&] {
    while (!building_stop) {
      std::unique_lock lock(map_mutex);
      if (!map_arrived.wait_for(lock, std::chrono::milliseconds(100), [&] { return map_points.has_value(); })) continue;
      std::vector<Eigen::Vector3f> points = std::move(*map_points);
      map_points.reset();
      lock.unlock();
      NdtMap map = NdtMap::build(points, mo);
      std::fprintf(stderr, "ndt_scanmatcher: map of %zu points, %zu voxels\n", points.size(), map.size());
      std::lock_guard swap(mutex);
      pending_map = std::move(map);
    }
  });
  auto map_reader = participant.reader<sensor_msgs::msg::PointCloud2>(
      "/map", transport::Qos::latched(), [&](const sensor_msgs::msg::PointCloud2& m, const transport::ReceiveInfo&) {
        std::string error;
        const auto cloud = transport::to_point_cloud(m, error);
        auto points = cloud ? finite_points(*cloud) : std::vector<Eigen::Vector3f>{};
        if (points.empty()) {
          std::fprintf(stderr, "ndt_scanmatcher: ignored a /map without points%s%s\n", error.empty() ? "" : ": ", error.c_str());
          return;
        }
        std::lock_guard lock(map_mutex);
        map_points = std::move(points);
        map_arrived.notify_one();
      });
  auto pose_callback = [&](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo&) {
    std::lock_guard lock(mutex);
    pending_pose = transport::to_isometry(m.pose().pose());
  };
  auto initialpose_reader = participant.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      "/initialpose", transport::Qos::system_default(), pose_callback);
  // /current_pose: an initial guess (GNSS, another localizer) taken while none is held.
  auto current_pose_reader = participant.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      "/current_pose", transport::Qos::system_default(),
      [&](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo& info) {
        if (!have_pose) pose_callback(m, info);
      });
  auto scan_reader = participant.reader<sensor_msgs::msg::PointCloud2>(
      p.text("input_topic", "/downsampled_pointcloud"), scan_qos,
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
        s.stamp = pipeline::from_ns(transport::to_nanoseconds(m.header().stamp()));
        s.received = Clock::now();
        dropped += queue.push(std::move(s));
      });

  pipeline::LocalizationPublisher publisher(participant, map_frame, base_frame, "ndt_scanmatcher");

  Trajectory estimate;
  estimate.extra_names = {"latency_ms", "iterations", "nvtl", "state"};
  std::uint64_t processed = 0;
  double last_processed = -1e300;
  std::fprintf(stderr, "ndt_scanmatcher: waiting for /map and %s\n", p.text("input_topic", "/downsampled_pointcloud").c_str());
  while (!pipeline::stop_requested()) {
    auto scan = queue.pop(std::chrono::milliseconds(100));
    if (!scan) continue;
    if (max_rate > 0 && scan->stamp - last_processed < 1.0 / max_rate - 1e-6) continue;
    std::optional<Twist> measured;
    // The prediction wants the wheels' motion up to this scan: wait a little for it.
    if (odometry) odometry->wait_past(scan->stamp, std::chrono::duration<double, std::milli>(odometry_wait_ms));
    {
      std::lock_guard lock(mutex);
      if (pending_map) localizer.set_map(std::move(*pending_map)), pending_map.reset();
      if (pending_pose) localizer.set_initial_pose(scan->stamp, *pending_pose), pending_pose.reset();
    }
    if (odometry && localizer.initialized()) measured = odometry->mean_twist(localizer.stamp(), scan->stamp);
    if (!localizer.initialized()) {
      if (initial) localizer.set_initial_pose(scan->stamp, *initial);
      else if (const auto g = pose_at(ground_truth, scan->stamp, 0.5)) localizer.set_initial_pose(scan->stamp, *g);
      else continue;  // no pose to start from yet
    }
    have_pose = true;
    if (localizer.map().empty()) continue;  // no map yet: nothing to match against
    const Localization l = localizer.process(scan->stamp, scan->points, {}, measured);
    last_processed = scan->stamp;
    ++processed;
    publisher.publish(scan->stamp, l, localizer.matched_points());
    const double latency = std::chrono::duration<double, std::milli>(Clock::now() - scan->received).count();
    publisher.publish_status(scan->stamp, l, localizer.matched_points().size(), l.ndt.time_ms, latency);
    estimate.poses.push_back({scan->stamp, l.pose, {latency, static_cast<double>(l.ndt.iterations), l.ndt.nvtl,
                                                    static_cast<double>(l.state)}});
  }
  queue.close();
  building_stop = true;
  builder.join();
  if (!trajectory_out.empty()) io::write_tum(trajectory_out, estimate);
  std::fprintf(stderr, "ndt_scanmatcher: %llu scans matched, %llu dropped (queue full), %llu skipped\n",
               static_cast<unsigned long long>(processed), static_cast<unsigned long long>(dropped.load()),
               static_cast<unsigned long long>(rejected.load()));
}

}  // namespace

int main(int argc, char** argv) {
  return ndtloc::pipeline::node_main(argc, argv, "ndt_scanmatcher",
                                     "/downsampled_pointcloud + /map -> /localized_pose, /tf, /ndt_status", run);
}
