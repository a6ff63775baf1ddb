#include "ndtloc/pipeline/daemon.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "ndtloc/core/odometry.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/io/urdf.hpp"
#include "ndtloc/pipeline/localization_publisher.hpp"
#include "ndtloc/pipeline/odometry_csv.hpp"
#include "ndtloc/pipeline/packet_source.hpp"
#include "ndtloc/pipeline/scan_queue.hpp"
#include "ndtloc/pipeline/twist_subscription.hpp"
#include "ndtloc/transport/cloud_subscriber.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/static_transforms.hpp"
#include "ndtloc/transport/transform_listener.hpp"

namespace ndtloc::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// base_link -> sensor through a URDF's fixed joints (the sensor may hang off a mast link).
Eigen::Isometry3d extrinsics_from_urdf(const std::string& path, const std::vector<io::UrdfJoint>& fixed,
                                       const std::string& base, const std::string& sensor) {
  TransformBuffer statics;
  for (const auto& j : fixed) {
    std::string error;
    if (!statics.set(j.parent, j.child, 0, j.parent_from_child, true, &error))
      throw std::runtime_error(path + ": joint '" + j.name + "': " + error);
  }
  std::string error;
  const auto t = statics.lookup(base, sensor, 0, &error);
  if (!t) throw std::runtime_error(path + ": no chain of fixed joints from " + base + " to " + sensor + ": " + error);
  return *t;
}

}  // namespace

struct Daemon::Impl {
  RunConfig config;
  Localizer localizer;
  Trajectory ground_truth;
  Trajectory estimate;
  std::unique_ptr<transport::Participant> participant;
  std::optional<LocalizationPublisher> publisher;
  transport::Writer<sensor_msgs::msg::PointCloud2> map_writer, downsampled_writer;
  transport::Reader<geometry_msgs::msg::PoseWithCovarianceStamped> initialpose_reader;
  std::unique_ptr<transport::StaticTransformBroadcaster> static_tf;
  std::unique_ptr<transport::TransformListener> tf_listener;  // when frames or odometry come from /tf
  bool have_extrinsics = true;                                // false until /tf_static has them
  std::optional<TwistBuffer> odometry_replay;           // from a CSV
  std::optional<TwistSubscription> odometry_live;       // from a topic
  std::optional<TwistBuffer> imu_replay;                // gyro rates from a CSV
  std::optional<TwistSubscription> imu_live;            // from sensor_msgs/Imu
  std::optional<Eigen::Matrix3d> base_from_imu;         // the gyro's axes in base_link, once known
  std::mutex pending_mutex;
  std::optional<Eigen::Isometry3d> pending_initial_pose;  // from /initialpose

  // Matcher scratch, kept between scans.
  std::vector<Eigen::Vector3f> base_points;
  std::vector<float> base_dt;

  explicit Impl(RunConfig c) : config(std::move(c)), localizer([&] {
                                  LocalizerOptions o = config.localizer;
                                  o.filter = config.filter;  // the crop is done before, in the sensor frame
                                  o.filter.min_range = 0, o.filter.max_range = std::numeric_limits<double>::infinity();
                                  o.deskew = config.deskew;
                                  return o;
                                }()) {}

  void publish_map(std::vector<Eigen::Vector3f> points);
  ScanRecord process(const SensorScan& scan);
  // The body twist over the scan from what measures it (wheel odometry from a file, a topic or
  // odom -> base_link on /tf; a gyro's rotation), none without; and odom -> base_link at `end`.
  std::optional<Twist> measured_motion(double start, double end, std::optional<Eigen::Isometry3d>& odom_from_base);
};

Daemon::Daemon(RunConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {
  Impl& d = *impl_;
  const RunConfig& c = d.config;
  if (!c.extrinsics_file.empty()) d.config.base_from_sensor = read_extrinsics(c.extrinsics_file, &d.config.sensor_frame);
  std::vector<io::UrdfJoint> urdf_joints;
  if (!c.urdf_file.empty()) {
    urdf_joints = io::fixed_joints(io::read_urdf(c.urdf_file));
    d.config.base_from_sensor = extrinsics_from_urdf(c.urdf_file, urdf_joints, c.base_frame, c.sensor_frame);
  }
  d.have_extrinsics = !c.extrinsics_from_tf;
  if (!c.ground_truth.empty()) d.ground_truth = io::read_tum(c.ground_truth);
  d.estimate.extra_names = {"latency_ms", "iterations", "nvtl", "state"};
  if (!c.odometry_csv.empty()) d.odometry_replay = read_odometry_csv(c.odometry_csv);
  if (!c.imu_csv.empty()) d.imu_replay = read_imu_csv(c.imu_csv);
  // The gyro's axes: base_link's own, a URDF's fixed joints, or /tf_static (looked up as scans come).
  if (c.imu_frame.empty() || c.imu_frame == c.base_frame)
    d.base_from_imu = Eigen::Matrix3d::Identity();
  else if (!urdf_joints.empty())
    d.base_from_imu = extrinsics_from_urdf(c.urdf_file, urdf_joints, c.base_frame, c.imu_frame).linear();
  else if (!c.dds)
    throw std::runtime_error(c.file + ": imu.frame " + c.imu_frame + ": not " + c.base_frame +
                             " and no URDF gives it; from /tf_static it needs dds.enabled");
  // The map: a file that cannot be read stops the start; the daemon would have nothing to match.
  std::vector<Eigen::Vector3f> points = finite_points(io::read_pcd(c.map_pcd));
  if (points.empty()) throw std::runtime_error(c.map_pcd + ": the map has no finite points");
  d.localizer.set_map(NdtMap::build(points, c.map));
  if (d.localizer.map().empty())
    throw std::runtime_error(c.map_pcd + ": no voxel of " + std::to_string(c.map.resolution) + " m has enough points");
  if (c.dds) {
    d.participant = std::make_unique<transport::Participant>(transport::ParticipantOptions::from_environment(c.node_name));
    auto& p = *d.participant;
    d.publisher.emplace(p, c.map_frame, c.base_frame, c.node_name + ": ndt_scan_matcher", d.config.sensor_frame,
                        c.publish_map_to_odom ? c.odom_frame : "");
    d.map_writer = p.writer<sensor_msgs::msg::PointCloud2>("/map", transport::Qos::latched());
    d.downsampled_writer = p.writer<sensor_msgs::msg::PointCloud2>("/downsampled_pointcloud", transport::Qos::sensor_data());
    d.initialpose_reader = p.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
        "/initialpose", transport::Qos::system_default(),
        [impl = impl_.get()](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo&) {
          std::lock_guard lock(impl->pending_mutex);
          impl->pending_initial_pose = transport::to_isometry(m.pose().pose());
        });
    if (!c.odometry_topic.empty()) d.odometry_live.emplace(p, c.odometry_topic);
    if (!c.imu_topic.empty()) d.imu_live.emplace(p, c.imu_topic, TwistSource::Imu);
    if (c.extrinsics_from_tf || c.publish_map_to_odom || c.odometry_from_tf || !d.base_from_imu)
      d.tf_listener = std::make_unique<transport::TransformListener>(p);
    // The static frames we know, for the graph (robot_state_publisher's role): the URDF's fixed
    // joints, or the one mount. From /tf_static they are somebody else's to publish.
    d.static_tf = std::make_unique<transport::StaticTransformBroadcaster>(p);
    for (const auto& j : urdf_joints) d.static_tf->send(transport::to_transform_stamped(j.parent_from_child, 0, j.parent, j.child));
    if (urdf_joints.empty() && !c.extrinsics_from_tf)
      d.static_tf->send(transport::to_transform_stamped(d.config.base_from_sensor, 0, c.base_frame, d.config.sensor_frame));
    d.publish_map(std::move(points));
  }
}

Daemon::~Daemon() = default;

const Trajectory& Daemon::estimate() const { return impl_->estimate; }

void Daemon::Impl::publish_map(std::vector<Eigen::Vector3f> points) {
  if (config.map_display_leaf > 0) {
    VoxelGridOptions o;
    o.leaf = Eigen::Vector3d::Constant(config.map_display_leaf);
    points = ndtloc::voxel_grid(points, o);
  }
  std_msgs::msg::Header h;
  h.frame_id(config.map_frame);
  h.stamp(transport::to_time(to_ns(
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count())));
  map_writer.write(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(points), h));
}

std::optional<Twist> Daemon::Impl::measured_motion(double start, double end,
                                                   std::optional<Eigen::Isometry3d>& odom_from_base) {
  const auto wait = std::chrono::duration<double, std::milli>(config.odometry_wait_ms);
  // From the last pose (or the scan's first firing, if later) to the scan's last firing.
  const double from = std::min(localizer.stamp(), start);
  std::optional<Twist> wheel;
  if (odometry_replay && localizer.initialized()) wheel = odometry_replay->mean_twist(from, end);
  if (odometry_live && localizer.initialized()) {
    odometry_live->wait_past(end, wait);
    wheel = odometry_live->mean_twist(from, end);
  }
  if (tf_listener && (config.odometry_from_tf || config.publish_map_to_odom)) {
    odom_from_base = tf_listener->wait_for(config.odom_frame, config.base_frame, end, wait);
    if (config.odometry_from_tf && odom_from_base && localizer.initialized())
      if (const auto before = tf_listener->lookup(config.odom_frame, config.base_frame, from); before && end - from > 1e-3)
        wheel = twist_between(*before, *odom_from_base, end - from);
  }
  if (!localizer.initialized() || (!imu_replay && !imu_live)) return wheel;
  // The gyro's rotation, with the wheels' (or the constant-velocity model's) translation.
  if (!base_from_imu && tf_listener)
    if (const auto t = tf_listener->lookup(config.base_frame, config.imu_frame, 0)) base_from_imu = t->linear();
  if (!base_from_imu) return wheel;
  std::optional<Twist> gyro;
  if (imu_replay) gyro = imu_replay->mean_twist(from, end);
  if (imu_live) {
    imu_live->wait_past(end, wait);
    gyro = imu_live->mean_twist(from, end);
  }
  if (!gyro) return wheel;
  Twist motion = wheel ? *wheel : localizer.twist();
  motion.angular = *base_from_imu * gyro->angular;
  return motion;
}

ScanRecord Daemon::Impl::process(const SensorScan& scan) {
  // The stamps as a message carries them: the node processes compute with exactly these numbers.
  const double end = as_message_time(scan.end);
  double first = 0;
  for (const float t : scan.dt) first = std::min(first, static_cast<double>(t));
  const double start = end + first;
  ScanRecord r;
  r.sequence = scan.sequence;
  r.stamp = end;
  r.points = scan.points.size();
  if (!have_extrinsics) {
    std::string error;
    if (const auto t = tf_listener->lookup(config.base_frame, config.sensor_frame, 0, &error)) {
      config.base_from_sensor = *t;
      have_extrinsics = true;
      const Vector6d v = vector_from_pose(*t);
      std::fprintf(stderr, "ndtloc: %s -> %s from /tf_static: %.3f %.3f %.3f m, %.2f %.2f %.2f deg\n",
                   config.base_frame.c_str(), config.sensor_frame.c_str(), v[0], v[1], v[2], v[3] * 180 / M_PI,
                   v[4] * 180 / M_PI, v[5] * 180 / M_PI);
    } else {
      r.skipped = "no " + config.base_frame + " -> " + config.sensor_frame + " transform yet (" + error + ")";
      return r;
    }
  }
  // Range crop in the sensor frame, then into base_link.
  to_base_frame(scan, config.base_from_sensor, config.filter.min_range, config.filter.max_range, base_points, base_dt);
  {
    std::lock_guard lock(pending_mutex);
    if (pending_initial_pose) {
      localizer.set_initial_pose(end, *pending_initial_pose);
      pending_initial_pose.reset();
    }
  }
  if (!localizer.initialized()) {
    if (config.initial_pose) {
      localizer.set_initial_pose(end, pose_from_vector(*config.initial_pose));
    } else if (config.initial_pose_from_ground_truth) {
      if (const auto p = pose_at(ground_truth, end, 0.5)) localizer.set_initial_pose(end, *p);
    }
  }
  // Deskew (to the scan's last firing), downsample and match: the localizer's.
  const auto match_start = Clock::now();
  std::optional<Eigen::Isometry3d> odom_from_base;
  const std::optional<Twist> measured = measured_motion(start, end, odom_from_base);
  const Localization l = localizer.process(end, base_points, base_dt, measured);
  const std::vector<Eigen::Vector3f>& filtered = localizer.matched_points();
  r.filtered = filtered.size();
  r.match_ms = ms_between(match_start, Clock::now());
  r.pose = l.pose;
  r.state = l.state;
  r.good = l.good;
  r.reason = l.reason;
  r.nvtl = l.ndt.nvtl;
  r.transform_probability = l.ndt.transform_probability;
  r.iterations = l.ndt.iterations;
  r.starts = l.starts;
  r.prediction = l.prediction;
  r.matched_points = filtered;

  if (publisher && localizer.initialized()) {
    publisher->publish(end, l, filtered, odom_from_base);
    if (downsampled_writer.matched() > 0) {  // the cloud costs a conversion: only for someone listening
      std_msgs::msg::Header h;
      h.stamp(transport::to_time(to_ns(end)));
      h.frame_id(config.base_frame);
      downsampled_writer.write(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(filtered), h));
    }
  }
  r.latency_ms = ms_between(scan.completed, Clock::now());
  if (publisher) publisher->publish_status(end, l, r.filtered, r.match_ms, r.latency_ms);
  if (!ground_truth.poses.empty())
    if (const auto truth = pose_at(ground_truth, end, 0.5)) {
      r.error_m = (truth->translation() - l.pose.translation()).norm();
      r.error_deg = Eigen::AngleAxisd(truth->linear().transpose() * l.pose.linear()).angle() * 180 / M_PI;
    }
  if (localizer.initialized())
    estimate.poses.push_back({end, l.pose,
                              {r.latency_ms, static_cast<double>(r.iterations), r.nvtl, static_cast<double>(r.state)}});
  return r;
}

DaemonSummary Daemon::run(const std::atomic<bool>& stop, const std::function<void(const ScanRecord&)>& on_scan) {
  Impl& d = *impl_;
  const RunConfig& c = d.config;
  DaemonSummary summary;
  const bool pausable = c.source == "pcap" && c.speed == 0;
  BoundedQueue<SensorScan> queue(c.queue, !pausable);
  std::atomic<std::uint64_t> scans{0}, dropped{0}, rejected{0};
  std::mutex skipped_mutex;
  auto offer = [&](SensorScan&& s) {
    ++scans;
    dropped += queue.push(std::move(s));
  };
  const auto wall_start = Clock::now();

  // The receive side: a thread of its own that never waits on the matcher (unless pausable).
  std::thread receiver;
  std::unique_ptr<transport::CloudSubscriber> cloud_subscriber;
  if (c.source == "topic") {
    if (!d.participant) throw std::runtime_error(c.file + ": source.type topic needs dds.enabled");
    cloud_subscriber = std::make_unique<transport::CloudSubscriber>(
        *d.participant, c.lidar_topic, c.reliable ? transport::Qos::lossless() : transport::Qos::sensor_data(),
        [&](PointCloud&& cloud, const std_msgs::msg::Header& h) {
          std::string error;
          auto s = scan_of_cloud(cloud, from_ns(transport::to_nanoseconds(h.stamp())), error);
          if (!s) {
            ++rejected;
            std::fprintf(stderr, "ndtloc: %s: skipped a cloud: %s\n", c.lidar_topic.c_str(), error.c_str());
            return;
          }
          s->sequence = scans;
          offer(std::move(*s));
        });
  } else {
    receiver = std::thread([&] {
      ScanDecoder decoder(c.decoder);
      std::vector<SensorScan> done;
      auto deliver = [&] {
        for (auto& s : done) offer(std::move(s));
        done.clear();
      };
      try {
        PacketSourceOptions source;
        if (c.source == "pcap") source.pcap = c.pcap, source.speed = c.speed;
        source.port = c.source == "udp" && c.port ? c.port : decoder.lidar_port();
        read_packets(source, [&] { return stop.load(); }, [&](std::span<const std::byte> payload, std::int64_t ns) {
          decoder.add(payload, ns, done);
          deliver();
          return true;
        });
        if (auto last = decoder.flush()) offer(std::move(*last));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "ndtloc: source stopped: %s\n", e.what());
      }
      std::lock_guard lock(skipped_mutex);
      summary.skipped_packets = decoder.skipped();
      queue.close();
    });
  }

  // The matcher: this thread.
  std::vector<double> latencies;
  while (!stop) {
    auto scan = queue.pop(std::chrono::milliseconds(100));
    if (!scan) {
      if (queue.closed_and_empty()) break;
      continue;
    }
    // A paused source handed the scan over when there was room: its latency starts now.
    if (pausable) scan->completed = std::max(scan->completed, Clock::now());
    ScanRecord r = d.process(*scan);
    if (!r.skipped.empty()) {
      if (summary.skipped_scans[r.skipped]++ == 0) std::fprintf(stderr, "ndtloc: skipped a scan: %s\n", r.skipped.c_str());
      continue;
    }
    ++summary.processed;
    if (queue.closed()) ++summary.processed_after_source_end;
    if (r.latency_ms > c.deadline_ms) ++summary.late;
    if (r.good) ++summary.good;
    if (r.state == TrackingState::Lost && !r.good) ++summary.lost;
    if (r.state == TrackingState::Initializing) ++summary.initializing;
    latencies.push_back(r.latency_ms);
    if (on_scan) on_scan(r);
    r.matched_points = {};  // the localizer's, overwritten by the next scan
    summary.records.push_back(r);
  }
  queue.close();
  if (receiver.joinable()) receiver.join();
  summary.scans = scans, summary.dropped = dropped;
  summary.queue_high_water = queue.high_water();
  summary.rejected_clouds = rejected + (cloud_subscriber ? cloud_subscriber->rejected() : 0);
  summary.latency_ms = statistics(latencies);
  if (d.tf_listener) summary.rejected_transforms = d.tf_listener->rejected();
  summary.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (summary.records.size() > 1) summary.data_s = summary.records.back().stamp - summary.records.front().stamp;
  return summary;
}

}  // namespace ndtloc::pipeline
