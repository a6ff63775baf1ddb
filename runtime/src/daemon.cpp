#include "ndtloc/runtime/daemon.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include <tbb/task_arena.h>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/compiled_map.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/occupancy_map.hpp"
#include "ndtloc/io/urdf.hpp"
#include "daemon_fusion.hpp"
#include "ndtloc/runtime/laser_scan_subscription.hpp"
#include "ndtloc/runtime/matcher_session.hpp"
#include "ndtloc/runtime/qos.hpp"
#include "ndtloc/runtime/packet_source.hpp"
#include "ndtloc/runtime/recorded_source.hpp"
#include "ndtloc/runtime/say_sparingly.hpp"
#include "ndtloc/runtime/scan_queue.hpp"
#include "ndtloc/transport/cloud_subscriber.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/viewer/dds_bridge.hpp"
#include "ndtloc/viewer/viewer_server.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/static_transforms.hpp"
#include "ndtloc/transport/transform_listener.hpp"

namespace ndtloc::runtime {
namespace {

using Clock = std::chrono::steady_clock;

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
  std::unique_ptr<transport::Participant> participant;
  std::unique_ptr<MatcherSession> session;
  std::unique_ptr<DaemonFusion> fusion;
  transport::Writer<sensor_msgs::msg::PointCloud2> map_writer, downsampled_writer;
  std::unique_ptr<transport::StaticTransformBroadcaster> static_tf;
  bool have_extrinsics = true;  // false until /tf_static has them
  // The viewer: its server and the bridge from our topics (gone before the participant).
  std::unique_ptr<viewer::ViewerServer> viewer;
  std::unique_ptr<viewer::DdsBridge> viewer_bridge;
  transport::Writer<geometry_msgs::msg::PoseWithCovarianceStamped> reference_writer;  // the ground truth, for the viewer
  Trajectory reference;

  // Matcher scratch, kept between scans.
  std::vector<Eigen::Vector3f> base_points;
  std::vector<float> base_dt;

  explicit Impl(RunConfig c) : config(std::move(c)) {}
  // The session first: its tile loader calls back into what is declared after it (/map).
  ~Impl() { session.reset(); }

  void publish_map(const PointCloud& map);
  // Tiles: the held set's voxel means, republished on /map with each set.
  std::mutex map_mutex;
  PointCloud held_map;
  bool map_ready = false;  // map_writer is up (under map_mutex)
  const ScanRecord& process(const SensorScan& scan);
};

namespace {
PointCloud means_of(const NdtMap& m) {
  std::vector<Eigen::Vector3f> means;
  means.reserve(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) means.push_back(m.voxel(i).mean.cast<float>());
  return xyz_cloud(means);
}
}  // namespace

Daemon::Daemon(RunConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {
  Impl& d = *impl_;
  const RunConfig& c = d.config;
  if (!c.extrinsics_file.empty()) d.config.base_from_sensor = read_extrinsics(c.extrinsics_file, &d.config.sensor_frame);
  std::vector<io::UrdfJoint> urdf_joints;
  std::optional<Eigen::Matrix3d> base_from_imu;
  if (!c.urdf_file.empty()) {
    urdf_joints = io::fixed_joints(io::read_urdf(c.urdf_file));
    d.config.base_from_sensor = extrinsics_from_urdf(c.urdf_file, urdf_joints, c.base_frame, c.sensor_frame);
    if (!c.imu_frame.empty() && c.imu_frame != c.base_frame)
      base_from_imu = extrinsics_from_urdf(c.urdf_file, urdf_joints, c.base_frame, c.imu_frame).linear();
  }
  d.have_extrinsics = !c.extrinsics_from_tf;
  // The matcher takes base_link points and nothing else of them: with the mount known now, the
  // decoder crops and moves each point as it fills the scan (one copy, not two).
  d.config.decoder.point_fields = false;
  if (d.have_extrinsics)
    d.config.decoder.to_base = BaseFrameCrop(d.config.base_from_sensor, c.filter.min_range, c.filter.max_range);
  // The map: a file that cannot be read stops the start; the daemon would have nothing to match.
  // A PCD or a tile directory is fitted here (from its own columns: one of doubles is converted to
  // floats once); a compiled map is indexed, whole or by tiles around the car.
  std::shared_ptr<const io::CompiledMap> compiled;
  PointCloud map;
  std::vector<Eigen::Vector2f> planar_map;  // ndt.mode: 2d: an occupancy map's points, or a 3-D map's slice
  if (c.planar_2d) {
    if (io::is_compiled_map(c.map_pcd) || c.map_tiles)
      throw std::runtime_error(c.file + ": ndt.mode: 2d takes an occupancy map (.yaml), a PCD or a tile directory, not " +
                               c.map_pcd + (c.map_tiles ? " with map.tiles" : ""));
    planar_map = io::read_planar_map_points(c.map_pcd, c.map_z_min, c.map_z_max);
    std::vector<Eigen::Vector3f> shown;
    shown.reserve(planar_map.size());
    for (const auto& p : planar_map) shown.emplace_back(p.x(), p.y(), 0.f);
    map = xyz_cloud(shown);
  } else if (io::is_compiled_map(c.map_pcd)) {
    compiled = std::make_shared<const io::CompiledMap>(c.map_pcd);
  } else {
    if (c.map_tiles) throw std::runtime_error(c.file + ": map.tiles needs a compiled map (ndtloc map compile), not " + c.map_pcd);
    map = io::read_map_cloud(c.map_pcd);
    if (!has_finite_point(map)) throw std::runtime_error(c.map_pcd + ": the map has no finite points");
  }
  if (c.dds) {
    const auto options = transport::ParticipantOptions::from_environment(c.node_name);
    if (const std::string w = transport::socket_buffer_warning(options); !w.empty()) std::fprintf(stderr, "ndtloc: %s\n", w.c_str());
    d.participant = std::make_unique<transport::Participant>(options);
  }
  // The session's localizer deskews and downsamples; the range crop is done before, in the sensor frame.
  SessionOptions session = c;
  session.localizer.filter = c.filter;
  session.localizer.filter.min_range = 0, session.localizer.filter.max_range = std::numeric_limits<double>::infinity();
  session.localizer.deskew = c.deskew;
  // A replay as fast as possible has no deadline to keep: every lost scan waits for its own search,
  // and the run is the same every time.
  if (c.replays() && c.speed == 0) session.localizer.background_search = false, session.wait_for_tiles = true;
  // Filters that publish TF own the frames: map -> base_link from the matcher would be a second parent.
  if (DaemonFusion::publishes_tf(c)) session.publish_tf = false;
  try {
    d.session = std::make_unique<MatcherSession>(session, d.participant.get(), c.node_name + ": ndt_scan_matcher",
                                                 d.config.sensor_frame, base_from_imu, c.extrinsics_from_tf);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(c.file + ": " + e.what());
  }
  if (c.planar_2d) d.session->set_maps_2d(NdtPyramid2d::build(planar_map, c.pyramid_2d(), c.map_2d));
  else if (!compiled) d.session->build_map(*PointView::of(map));
  else if (c.map_tiles)
    // /map follows the tiles: each set's voxel means, latched, for viewers (set once DDS is up).
    d.session->use_tiles(compiled, *c.map_tiles, [&d](const NdtMap& m) {
      std::lock_guard lock(d.map_mutex);
      d.held_map = means_of(m);
      if (!d.map_ready) return;
      tbb::task_arena alone(1, 1);  // on the loader's thread alone, at its priority
      alone.execute([&] { d.publish_map(d.held_map); });
    });
  else d.session->set_maps(NdtPyramid{io::read_compiled_levels(*compiled)});
  if (!d.session->has_map())
    throw std::runtime_error(c.map_pcd + (c.planar_2d ? ": no 2-D cell of " + std::to_string(c.map_2d.cell) + " m has 3 points"
                                                      : ": no voxel of " + std::to_string(c.map.resolution) + " m has enough points"));
  if (d.participant) {
    auto& p = *d.participant;
    if (c.viewer) {
      viewer::ViewerOptions vo;
      vo.listen = c.viewer_listen;
      try {
        d.viewer = std::make_unique<viewer::ViewerServer>(vo);
      } catch (const std::runtime_error& e) {
        // Localizing matters more than looking: the daemon runs on without it.
        std::fprintf(stderr, "ndtloc: the viewer is off: %s\n", e.what());
      }
    }
    if (d.viewer) {
      viewer::BridgeOptions bo;
      bo.map_leaf = c.viewer_map_leaf;
      bo.score_resolution = c.viewer_score_resolution;
      // A compiled map's /map is its finest voxels' means, one a voxel: the bridge scores in voxels
      // twice as large, so that each holds a surface's few means.
      if (compiled && !compiled->settings().resolutions.empty())
        bo.score_resolution = std::max(bo.score_resolution, 2 * compiled->settings().resolutions.back());
      d.viewer_bridge = std::make_unique<viewer::DdsBridge>(p, *d.viewer, viewer::viewer_topics(), bo);
      if (!c.ground_truth.empty()) {
        d.reference = io::read_tum(c.ground_truth);
        d.reference_writer = p.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/reference_pose", transport::Qos::system_default());
      }
      std::fprintf(stderr, "ndtloc: viewer on http://%s/\n", c.viewer_listen.c_str());
    }
    d.map_writer = p.writer<sensor_msgs::msg::PointCloud2>("/map", transport::Qos::latched());
    d.downsampled_writer = p.writer<sensor_msgs::msg::PointCloud2>("/downsampled_pointcloud", transport::Qos::sensor_data());
    // The static frames we know, for the graph (robot_state_publisher's role): the URDF's fixed
    // joints, or the one mount. From /tf_static they are somebody else's to publish.
    d.static_tf = std::make_unique<transport::StaticTransformBroadcaster>(p);
    for (const auto& j : urdf_joints) d.static_tf->send(transport::to_transform_stamped(j.parent_from_child, 0, j.parent, j.child));
    if (urdf_joints.empty() && !c.extrinsics_from_tf)
      d.static_tf->send(transport::to_transform_stamped(d.config.base_from_sensor, 0, c.base_frame, d.config.sensor_frame));
    // A compiled map has no points left: its voxels' means stand for it.
    std::lock_guard lock(d.map_mutex);
    if (compiled) map = c.map_tiles ? d.held_map : means_of(d.session->map());
    d.publish_map(map);
    d.map_ready = true;
  }
  if (!c.fusion.empty()) {
    // The fixed frames the daemon knows, for the filters' sensors.
    std::vector<StaticTransform> statics;
    for (const auto& j : urdf_joints) statics.push_back({j.parent, j.child, j.parent_from_child});
    if (urdf_joints.empty() && !c.extrinsics_from_tf) statics.push_back({c.base_frame, d.config.sensor_frame, d.config.base_from_sensor});
    try {
      d.fusion = std::make_unique<DaemonFusion>(d.config, d.participant.get(), std::move(statics));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(c.file + ": " + e.what());
    }
  }
}

Daemon::~Daemon() = default;

void Daemon::Impl::publish_map(const PointCloud& map) {
  std::vector<Eigen::Vector3f> points;
  if (config.map_display_leaf > 0) {
    VoxelGridOptions o;
    o.leaf = Eigen::Vector3d::Constant(config.map_display_leaf);
    points = ndtloc::voxel_grid(*PointView::of(map), o);
  } else {
    points = finite_points(map);
  }
  const auto h = transport::header_now(config.map_frame);
  map_writer.write(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(points), h));
}

const ScanRecord& Daemon::Impl::process(const SensorScan& scan) {
  // The stamps as a message carries them: the node processes compute with exactly these numbers.
  const double end = as_message_time(scan.end);
  double first = 0;
  for (const float t : scan.dt) first = std::min(first, static_cast<double>(t));
  const double start = end + first;
  if (!have_extrinsics) {
    std::string error;
    if (const auto t = session->transforms()->lookup(config.base_frame, config.sensor_frame, 0, &error)) {
      config.base_from_sensor = *t;
      have_extrinsics = true;
      const Vector6d v = vector_from_pose(*t);
      std::fprintf(stderr, "ndtloc: %s -> %s from /tf_static: %.3f %.3f %.3f m, %.2f %.2f %.2f deg\n",
                   config.base_frame.c_str(), config.sensor_frame.c_str(), v[0], v[1], v[2], v[3] * 180 / M_PI,
                   v[4] * 180 / M_PI, v[5] * 180 / M_PI);
    } else {
      // No points to match: the session records the skip under this reason.
      return session->skip(scan.sequence, end,
                           "no " + config.base_frame + " -> " + config.sensor_frame + " transform yet (" + error + ")");
    }
  }
  // Range crop in the sensor frame, then into base_link (done by the decoder when it knew the mount).
  if (!scan.base_frame)
    to_base_frame(scan, config.base_from_sensor, config.filter.min_range, config.filter.max_range, base_points, base_dt);
  const std::span<const Eigen::Vector3f> points = scan.base_frame ? scan.points : base_points;
  const std::span<const float> dt = scan.base_frame ? scan.dt : base_dt;
  const ScanRecord& r = session->process(scan.sequence, start, end, points, dt, scan.completed);
  if (r.skipped.empty() && !reference.poses.empty() && reference_writer.matched() > 0)
    if (const auto p = pose_at(reference, end, 0.5)) {
      geometry_msgs::msg::PoseWithCovarianceStamped m;
      m.header().stamp(transport::to_time(to_ns(end)));
      m.header().frame_id(config.map_frame);
      m.pose().pose(transport::to_pose(*p));
      reference_writer.write(m);
    }
  if (r.skipped.empty() && session->localizer().initialized() && downsampled_writer.matched() > 0) {
    // The cloud costs a conversion: only for someone listening.
    std_msgs::msg::Header h;
    h.stamp(transport::to_time(to_ns(end)));
    h.frame_id(config.base_frame);
    downsampled_writer.write(transport::to_point_cloud2(r.matched_points, h));
  }
  return r;
}

DaemonSummary Daemon::run(const std::atomic<bool>& stop, const std::function<void(const ScanRecord&)>& on_scan) {
  Impl& d = *impl_;
  const RunConfig& c = d.config;
  DaemonSummary summary;
  const bool pausable = c.replays() && c.speed == 0;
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
  std::optional<LaserScanSubscription> laser_scans;
  if (c.source == "topic" && c.planar_2d) {
    if (!d.participant) throw std::runtime_error(c.file + ": source.type topic needs dds.enabled");
    laser_scans.emplace(*d.participant, c.lidar_topic, scan_qos(c.reliable), "ndtloc",
                        [&](SensorScan&& s, const std::string&) -> std::string {
                          s.sequence = scans;
                          offer(std::move(s));
                          return "";
                        });
  } else if (c.source == "topic") {
    if (!d.participant) throw std::runtime_error(c.file + ": source.type topic needs dds.enabled");
    cloud_subscriber = std::make_unique<transport::CloudSubscriber>(
        *d.participant, c.lidar_topic, scan_qos(c.reliable),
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
      std::map<std::string, std::uint64_t> skipped_messages;
      try {
        if (c.source == "scans" || c.source == "bag") {
          const RecordedSourceOptions recorded{c.scans, c.scan_times, c.bag, c.bag_topic, c.speed};
          read_recorded_scans(recorded, [&] { return stop.load(); }, decoder, [&](SensorScan&& s) {
            s.sequence = scans;
            offer(std::move(s));
          }, skipped_messages);
        } else {
          PacketSourceOptions source;
          if (c.source == "pcap") source.pcap = c.pcap, source.speed = c.speed, source.loop = c.loop;
          source.port = c.source == "udp" && c.port ? c.port : decoder.lidar_port();
          read_packets(source, [&] { return stop.load(); }, [&](std::span<const std::byte> payload, std::int64_t ns) {
            decoder.add(payload, ns, done);
            deliver();
            return true;
          });
          if (auto last = decoder.flush()) offer(std::move(*last));
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "ndtloc: source stopped: %s\n", e.what());
      }
      std::lock_guard lock(skipped_mutex);
      summary.skipped_packets = decoder.skipped();
      for (const auto& [why, n] : skipped_messages) summary.skipped_packets[why] += n;
      queue.close();
    });
  }

  // The source stops and its thread is joined when the matcher is done (before the summary reads
  // what the thread counted), and however else this thread leaves (an error escaping below).
  struct StopSource {
    BoundedQueue<SensorScan>& queue;
    std::thread& receiver;
    void operator()() {
      queue.close();
      if (receiver.joinable()) receiver.join();
    }
    ~StopSource() { (*this)(); }
  } stop_source{queue, receiver};

  // The matcher: this thread. One scan's failure is not the daemon's: counted, said sparingly, and
  // the next scan handled as if it had not come.
  ScanFailures failures("ndtloc");
  while (!stop) {
    auto scan = queue.pop(std::chrono::milliseconds(100));
    if (!scan) {
      if (queue.closed_and_empty()) break;
      continue;
    }
    try {
      // A paused source handed the scan over when there was room: its latency starts now.
      if (pausable) scan->completed = std::max(scan->completed, Clock::now());
      const ScanRecord& r = d.process(*scan);
      if (!r.skipped.empty()) {
        if (d.session->statistics().skipped.at(r.skipped) == 1) std::fprintf(stderr, "ndtloc: skipped a scan: %s\n", r.skipped.c_str());
        continue;
      }
      if (queue.closed()) ++summary.processed_after_source_end;
      if (d.fusion) d.fusion->on_scan(r);
      if (on_scan) on_scan(r);
    } catch (const std::exception& e) {
      failures.record(scan->end, e.what());
    }
  }
  stop_source();
  summary.failed_scans = failures.count();
  const SessionStatistics& st = d.session->statistics();
  summary.scans = scans, summary.dropped = dropped;
  summary.queue_high_water = queue.high_water();
  summary.processed = st.processed, summary.late = st.late, summary.good = st.good, summary.lost = st.lost;
  summary.initializing = st.initializing, summary.clock_jumps = st.clock_jumps;
  summary.trajectory_lost = st.trajectory_lost;
  summary.skipped_scans = st.skipped;
  summary.max_tracked_error_m = st.max_tracked_error_m;
  summary.monitors = st.monitors;
  summary.rejected_clouds = rejected + (cloud_subscriber ? cloud_subscriber->rejected() : 0) + (laser_scans ? laser_scans->rejected() : 0);
  summary.latency_ms = st.latency_ms.summary();
  summary.tiles = d.session->tile_statistics();
  if (summary.tiles) summary.latency_while_tiles_load_ms = st.latency_while_tiles_load_ms.summary();
  if (auto* tf = d.session->transforms()) summary.rejected_transforms = tf->rejected();
  summary.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (st.processed > 1) summary.data_s = st.last_stamp - st.first_stamp;
  if (d.fusion) summary.fusion = d.fusion->summary();
  return summary;
}

}  // namespace ndtloc::runtime
