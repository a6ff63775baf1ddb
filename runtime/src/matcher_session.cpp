#include "ndtloc/runtime/matcher_session.hpp"

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include <tbb/task_arena.h>

#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/match_quality.hpp"
#include "ndtloc/core/odometry.hpp"
#include "ndtloc/core/score_grid.hpp"
#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "background_search.hpp"
#include "ndtloc/runtime/localization_publisher.hpp"
#include "ndtloc/io/bag_twists.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/core/stamp.hpp"
#include "ndtloc/runtime/fusion_messages.hpp"
#include "ndtloc/runtime/gnss_start.hpp"
#include "streamed_trajectory.hpp"
#include "ndtloc/runtime/map_datum.hpp"
#include "ndtloc/runtime/twist_subscription.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/transform_listener.hpp"

namespace ndtloc::runtime {
namespace {

using Clock = MatcherSession::Clock;

// Seconds since the last pose beyond which the wheels are dead-reckoned rather than averaged.
constexpr double kLongSpan = 0.5;
// A scan at most this much older than the last one came late (reordered on the way): skipped. An
// older one means the clock went back (a looping recording, sim time restarted, a clock stepped).
constexpr double kLateScan = 1.0;

double ms_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

LocalizerOptions localizer_options(const SessionOptions& o) {
  LocalizerOptions l = o.localizer;
  l.ndt.threads = o.threads;
  return l;
}

// The global search judges its best as the Localizer judges a search's match.
GlobalSearchOptions global_options(const SessionOptions& o) {
  GlobalSearchOptions g = o.global.search;
  g.min_fit = std::max(o.localizer.search_min_fit, o.global.min_fit);
  g.min_sharpness = o.localizer.min_sharpness;
  g.min_contrast = std::max(g.min_contrast, 2 * o.localizer.min_contrast);
  g.min_nvtl = o.localizer.min_nvtl > 0 ? o.localizer.min_nvtl + o.localizer.relocalize_margin : 0.0;
  g.threads = o.threads;
  return g;
}

// A pose given with its uncertainty (RViz's "2D Pose Estimate" is a click): searched within three
// standard deviations of it, and never less than the settings' minimum.
GlobalSearchPrior prior_around(const Eigen::Isometry3d& pose, const Eigen::Matrix<double, 6, 6>& covariance,
                               const GlobalSearchSettings& g) {
  GlobalSearchPrior p;
  p.center = pose.translation().head<2>();
  const double sxy = std::sqrt(std::max({covariance(0, 0), covariance(1, 1), 0.0}));
  p.radius = std::max(3 * (std::isfinite(sxy) ? sxy : 0.0), g.min_radius);
  p.yaw = yaw_of(pose);
  const double syaw = std::sqrt(std::max(covariance(5, 5), 0.0));
  p.yaw_tolerance = std::max(3 * (std::isfinite(syaw) ? syaw : 0.0), g.min_yaw_deg * M_PI / 180);
  return p;
}

}  // namespace

struct MatcherSession::Impl {
  SessionOptions options;
  // Every parallel step of the session (deskew, downsampling, NDT, map builds) runs here: the
  // options' thread count bounds all of it, whichever thread asks.
  tbb::task_arena arena;
  std::string log_name;  // how its lines on stderr begin
  transport::Participant* participant = nullptr;
  Localizer localizer;
  Trajectory ground_truth;
  // Where the configuration says the car starts (an initial pose, the ground truth's first).
  std::optional<Eigen::Vector3d> configured_start() const {
    if (options.initial_pose) return options.initial_pose->head<3>();
    if (options.initial_pose_from_ground_truth && !ground_truth.poses.empty())
      return ground_truth.poses.front().pose.translation();
    return std::nullopt;
  }
  std::optional<io::TumWriter> trajectory;
  std::optional<LocalizationPublisher> publisher;
  transport::Reader<geometry_msgs::msg::PoseWithCovarianceStamped> initialpose_reader, current_pose_reader;
  std::unique_ptr<transport::TransformListener> tf_listener;
  std::optional<TwistBuffer> odometry_replay, imu_replay;    // from CSV files
  std::optional<TwistSubscription> odometry_live, imu_live;  // from topics
  std::optional<Eigen::Matrix3d> base_from_imu;              // the gyro's axes in base_link, once known
  // initial_pose: gnss. Fixes from a CSV are handed over as the scans pass them; from a topic as
  // they come (under pending_mutex).
  std::optional<GnssStart> gnss;
  std::optional<MapDatum> gnss_datum;  // to start again with
  std::vector<io::msg::NavSatFix> gnss_fixes;
  std::size_t next_fix = 0;
  transport::Reader<sensor_msgs::msg::NavSatFix> gnss_reader;
  bool gnss_waiting_said = false;

  // What other threads hand over, taken before a scan.
  std::mutex pending_mutex;
  struct GivenPose {
    Eigen::Isometry3d pose;
    std::optional<Eigen::Matrix<double, 6, 6>> covariance;  // /initialpose's: searched within
  };
  std::optional<GivenPose> pending_pose;
  // A map as the session uses it: its levels and the global search's grid.
  struct BuiltMap {
    NdtPyramid maps;
    std::shared_ptr<const ScoreGrid> grid;
    std::optional<NdtPyramid2d> planar;  // ndt.mode: 2d - the planar levels instead
    std::size_t size() const { return planar ? planar->finest().size() : maps.finest().size(); }
  };
  std::optional<BuiltMap> pending_map;
  // Tiles of a compiled map instead of one map (declared after what its thread hands sets to).
  std::unique_ptr<TileLoader> tiles;
  std::atomic<bool> has_pose{false};

  // The map builder: a thread of its own, so that neither matching nor delivery waits for a build.
  std::mutex build_mutex;
  std::condition_variable build_wanted;
  std::optional<PointCloud> to_build;
  bool stopping = false;
  std::thread builder;

  // The re-localization search off the matching path (localizer.background_search), and the loss
  // it works on: a new loss, map or initial pose makes what it finds for the old one stale.
  std::optional<BackgroundSearch> search;
  std::uint64_t search_epoch = 0;
  bool searching = false;
  // The global search: the map's grid (none when disabled), the area a given pose is searched
  // within (until the next good match), an inline registration for it (no background search), the
  // time of the last good match and the last thing the search said.
  std::shared_ptr<const ScoreGrid> grid;
  std::optional<GlobalSearchPrior> given_area;
  NdtRegistration global_ndt;
  double good_stamp = 0;
  std::optional<double> global_stamp;  // of the last inline query
  bool disk_search = false;            // global_wanted's area is the lost prediction's disk
  std::string global_said;
  std::string failure_said;  // the last failed scan's error, said once until another comes

  ScanRecord record;
  SessionStatistics stats;
  // The monitors' state (matcher_diagnostics.hpp): the estimate against the wheels, the scans not
  // matched well in a row, where the map last changed, the status's message.
  PoseInstabilityMonitor instability;
  std::uint64_t not_good_in_a_row = 0;
  std::optional<Eigen::Vector2d> map_changed_at;
  std::string status_text;
  std::optional<double> latest_end;  // the newest scan's stamp

  // The clock went back: what the session knew is of another time. The pose, a search and the
  // GNSS fixes handed over go; the start is found again as at the first scan (the odometry, IMU
  // and /tf buffers start again by themselves at their first sample that old).
  void start_again(double end) {
    std::fprintf(stderr, "%s: the clock went back %.3f s (%.3f -> %.3f; a looping recording?): starting again, "
                 "the pose found as at the start\n", log_name.c_str(), *latest_end - end, *latest_end, end);
    ++stats.clock_jumps;
    localizer.forget();
    instability.reset();
    has_pose = false;
    if (searching) search->cancel(), searching = false;
    ++search_epoch;
    given_area.reset();
    global_stamp.reset();
    good_stamp = end;
    if (gnss) {
      std::lock_guard lock(pending_mutex);  // a topic's fixes arrive on another thread
      gnss.emplace(*gnss_datum, options.gnss_start);
      next_fix = 0;
    }
  }

  explicit Impl(SessionOptions o)
      : options(std::move(o)),
        arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic),
        localizer(localizer_options(options)),
        global_ndt(localizer_options(options).ndt),
        instability(options.diagnostics.instability, options.localizer.motion) {
    // The 2-D NDT's search runs inline; its map has no global search grid.
    if (options.planar_2d) options.localizer.background_search = false, options.global.enabled = false;
    if (options.localizer.background_search) search.emplace(options.localizer);
    options.map.kdtree = options.localizer.ndt.search == NeighbourSearch::Radius;  // only RADIUS uses it
  }

  BuiltMap build(PointView points) {
    Impl::BuiltMap b;
    if (options.planar_2d) {
      // The slice of the 3-D points at the scanner's height.
      std::vector<Eigen::Vector2f> slice;
      for (std::size_t i = 0; i < points.size(); ++i)
        if (points.finite(i) && points.z(i) >= options.map_z_min && points.z(i) <= options.map_z_max)
          slice.emplace_back(points.x(i), points.y(i));
      arena.execute([&] { b.planar = NdtPyramid2d::build(slice, options.pyramid_2d(), options.map_2d); });
      return b;
    }
    arena.execute([&] {
      const std::vector<double> levels = options.pyramid();
      b.maps = NdtPyramid::build(points, levels, options.map);
      b.grid = grid_of(b.maps.finest());
    });
    return b;
  }
  std::shared_ptr<const ScoreGrid> grid_of(const NdtMap& map) const {
    if (!options.global.enabled || map.empty()) return nullptr;
    return std::make_shared<const ScoreGrid>(ScoreGrid::build(map, options.global.grid));
  }
  // Maps built elsewhere (a compiled map's levels, coarsest first): the session's map options are
  // theirs, but for the kd-tree, which the session's own search decides.
  void take_levels(NdtMapOptions finest, std::span<const double> levels) {
    finest.kdtree = options.map.kdtree;
    options.map = finest;
    options.map_resolutions.assign(levels.begin(), levels.end() - 1);
  }
  void use(BuiltMap b) {
    if (b.planar) localizer.set_maps_2d(std::move(*b.planar));
    else localizer.set_maps(std::move(b.maps));
    grid = std::move(b.grid);
    map_changed_at.reset();
    if (localizer.initialized()) map_changed_at = localizer.pose().translation().head<2>();
  }
  ~Impl() {
    if (builder.joinable()) {
      {
        std::lock_guard lock(build_mutex);
        stopping = true;
      }
      build_wanted.notify_all();
      builder.join();
    }
  }

  void build_maps() {
    for (;;) {
      std::unique_lock lock(build_mutex);
      build_wanted.wait(lock, [&] { return stopping || to_build.has_value(); });
      if (stopping) return;
      PointCloud offered = std::move(*to_build);
      to_build.reset();
      lock.unlock();
      // From the message's own columns (a cloud of doubles is converted once).
      const PointCloud cloud = with_float_xyz(std::move(offered));
      BuiltMap map = build(*PointView::of(cloud));
      std::fprintf(stderr, "%s: map of %zu points, %zu %s\n", log_name.c_str(), cloud.size(), map.size(),
                   map.planar ? "2-D cells" : "voxels");
      std::lock_guard swap(pending_mutex);
      pending_map = std::move(map);
    }
  }

  std::optional<Twist> measured_motion(double start, double end, std::optional<Eigen::Isometry3d>& odom_from_base);
  std::optional<Eigen::Isometry3d> gnss_start_pose(double end);
  std::optional<GlobalSearchPrior> gnss_area(double end);
  std::optional<GlobalSearchPrior> global_wanted(double end, const Localization& l);
  // Inline: true when it placed the localizer on this scan (l then reports the found match).
  bool global_inline(double end, Localization& l, const GlobalSearchPrior& prior);
  // How global_wanted's query is judged, inline or in the background: the whole map as settled; the
  // prediction's disk as this session's good matches calibrate a search's.
  GlobalSearchOptions search_options() const {
    GlobalSearchOptions g = global_options(options);
    if (!disk_search) return g;
    g.min_fit = localizer.search_fit();
    return g;
  }
  void say_global(const BackgroundSearch::GlobalReport& report);
  // The monitors' figures and the verdict of a matched scan, and the status's message.
  void monitor(ScanRecord& r, bool had_pose, const std::optional<Twist>& wheels);
  double yaw_turned(double from, double to);
};

void MatcherSession::Impl::monitor(ScanRecord& r, bool had_pose, const std::optional<Twist>& wheels) {
  const DiagnosticsOptions& d = options.diagnostics;
  not_good_in_a_row = r.good ? 0 : not_good_in_a_row + 1;
  r.skipped_in_a_row = not_good_in_a_row;
  if (had_pose) {
    const Eigen::Vector2d here = r.pose.translation().head<2>();
    if (!map_changed_at) map_changed_at = here;
    r.distance_since_map_m = (here - *map_changed_at).norm();
    r.ellipse = error_ellipse(r.covariance, r.pose, d.ellipse_scale);
    r.instability = instability.add(r.stamp, r.pose, r.covariance, r.good, wheels);
  }
  r.verdict = judge(r, d, options.deadline_ms);
  describe(r, r.verdict, status_text);
}

double MatcherSession::Impl::yaw_turned(double from, double to) {
  // The yaw turned along the track, from whichever rate source there is.
  std::optional<Twist> w;
  if (odometry_replay) w = odometry_replay->mean_twist(from, to);
  if (!w && odometry_live) w = odometry_live->mean_twist(from, to);
  if (!w && base_from_imu && imu_replay) w = imu_replay->mean_twist(from, to);
  if (!w && base_from_imu && imu_live) w = imu_live->mean_twist(from, to);
  if (!w) return 0.0;
  const Eigen::Vector3d rate = (odometry_replay || odometry_live) ? w->angular : Eigen::Vector3d(*base_from_imu * w->angular);
  return rate.z() * (to - from);
}

std::optional<Eigen::Isometry3d> MatcherSession::Impl::gnss_start_pose(double end) {
  std::lock_guard lock(pending_mutex);
  const auto pose = gnss->pose(end, [this](double from, double to) { return yaw_turned(from, to); });
  if (pose) {
    const Vector6d v = vector_from_pose(*pose);
    std::fprintf(stderr, "%s: initial pose from GNSS: x %.2f y %.2f z %.2f yaw %.1f deg (%llu fixes used, %llu refused)\n",
                 log_name.c_str(), v[0], v[1], v[2], v[5] * 180 / M_PI, static_cast<unsigned long long>(gnss->used()),
                 static_cast<unsigned long long>(gnss->refused()));
  } else if (!gnss_waiting_said) {
    gnss_waiting_said = true;
    std::fprintf(stderr, "%s: initial pose from GNSS: %s\n", log_name.c_str(), gnss->waiting_for().c_str());
  }
  return pose;
}

std::optional<GlobalSearchPrior> MatcherSession::Impl::gnss_area(double end) {
  std::lock_guard lock(pending_mutex);
  const auto fix = gnss->latest();
  if (!fix || end - fix->stamp > 5.0 || fix->stamp - end > 1.0) return std::nullopt;
  // The disk of the newest fix; once the track gives a heading, that too (and the position carried
  // along it to the scan).
  GlobalSearchPrior p;
  p.center = fix->map.head<2>();
  p.radius = std::max(3 * fix->sigma, options.global.min_radius);
  if (const auto pose = gnss->pose(end, [this](double from, double to) { return yaw_turned(from, to); })) {
    p.center = pose->translation().head<2>();
    p.yaw = yaw_of(*pose), p.yaw_tolerance = options.global.min_yaw_deg * M_PI / 180;
  }
  return p;
}

std::optional<GlobalSearchPrior> MatcherSession::Impl::global_wanted(double end, const Localization& l) {
  disk_search = false;
  if (!grid || l.good) return std::nullopt;
  if (!localizer.initialized()) {
    if (options.initial_pose_search) return GlobalSearchPrior{};
    if (gnss) return gnss_area(end);
    return std::nullopt;
  }
  if (given_area) return given_area;
  // Lost with a prediction too uncertain for the local search's rings to cover (keyframes far apart, a
  // loss that lasts): the prediction's 3-sigma disk, about its heading.
  // (Its 3 sigma beyond the widest ring, 3 search_radius; a lost scan's covariance is the prediction's.)
  if (l.state == TrackingState::Lost && l.uncertainty.position > options.localizer.search_radius) {
    disk_search = true;
    return prior_around(l.prediction, l.covariance, options.global);
  }
  // Not placed for long (lost, or a start that never matched): the whole map, or the GNSS disk.
  const double after = options.global.after_lost_s;
  if (l.state != TrackingState::Tracking && after > 0 && end - good_stamp >= after) {
    if (gnss)
      if (auto area = gnss_area(end)) return area;
    return GlobalSearchPrior{};
  }
  return std::nullopt;
}

void MatcherSession::Impl::say_global(const BackgroundSearch::GlobalReport& report) {
  if (report.accepted) {
    const Vector6d v = vector_from_pose(report.pose);
    std::fprintf(stderr, "%s: global search: found x %.2f y %.2f z %.2f yaw %.1f deg for the scan at %.3f (%.0f ms)\n",
                 log_name.c_str(), v[0], v[1], v[2], v[5] * 180 / M_PI, report.stamp, report.time_ms);
    global_said.clear();
  } else if (report.reason != global_said) {
    std::fprintf(stderr, "%s: global search: not accepted: %s (%.0f ms)\n", log_name.c_str(), report.reason.c_str(),
                 report.time_ms);
    global_said = report.reason;
  }
}

bool MatcherSession::Impl::global_inline(double end, Localization& l, const GlobalSearchPrior& prior) {
  // Paced as the background search is by its own run time: a replay does not query the whole map
  // every scan. The prediction's disk is searched for every lost scan: it is this scan's own search.
  if (!disk_search && global_stamp && end - *global_stamp < options.global.every_s && end >= *global_stamp) return false;
  global_stamp = end;
  GlobalSearchResult r;
  const GlobalSearchOptions g = search_options();
  arena.execute([&] { r = global_search(*grid, localizer.maps(), global_ndt, localizer.matched_points(), prior, g); });
  say_global({search_epoch, end, r.accepted, r.reason, r.time_ms, r.accepted ? r.hypotheses.front().pose : Eigen::Isometry3d::Identity()});
  if (!r.accepted) return false;
  good_stamp = end;
  // Found around this scan's own prediction, as its local search would have found it: this scan is
  // good. Anywhere else, the next scan must match there first.
  if (disk_search && localizer.take(end, r.hypotheses.front().match, l)) return true;
  localizer.place(end, l.prediction, r.hypotheses.front().pose);
  return false;
}

MatcherSession::MatcherSession(SessionOptions options, transport::Participant* participant,
                               const std::string& status_name, const std::string& hardware_id,
                               std::optional<Eigen::Matrix3d> base_from_imu, bool listen_tf)
    : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& s = *impl_;
  const SessionOptions& o = s.options;
  s.log_name = status_name;
  s.participant = participant;
  if (!o.ground_truth.empty()) s.ground_truth = io::read_tum(o.ground_truth);
  if (!o.odometry_csv.empty()) s.odometry_replay = io::read_odometry_csv(o.odometry_csv);
  if (!o.imu_csv.empty()) s.imu_replay = io::read_imu_csv(o.imu_csv);
  if (!o.odometry_bag_topic.empty()) s.odometry_replay = io::read_odometry_bag(o.odometry_bag, o.odometry_bag_topic);
  if (!o.imu_bag_topic.empty()) s.imu_replay = io::read_imu_bag(o.imu_bag, o.imu_bag_topic);
  if (o.initial_pose_from_gnss) {
    if (o.gnss_datum.empty()) throw std::runtime_error("initial_pose gnss: gnss.datum is missing (the map's MAP.datum.yaml)");
    s.gnss_datum = read_map_datum_file(o.gnss_datum);
    s.gnss.emplace(*s.gnss_datum, o.gnss_start);
    if (!o.gnss_csv.empty()) s.gnss_fixes = io::read_gnss_csv(o.gnss_csv);
    if (!o.gnss_bag_topic.empty()) s.gnss_fixes = io::read_fixes_bag(o.gnss_bag, o.gnss_bag_topic);
    if (!o.gnss_topic.empty() && !participant) throw std::runtime_error("gnss.topic needs DDS");
  }
  if (!participant && (!o.odometry_topic.empty() || !o.imu_topic.empty() || o.needs_tf()))
    throw std::runtime_error("odometry or IMU topics and /tf need DDS");
  // The gyro's axes: the caller's, base_link's own, or /tf_static (looked up as scans come).
  s.base_from_imu = base_from_imu;
  if (!s.base_from_imu && (o.imu_frame.empty() || o.imu_frame == o.base_frame)) s.base_from_imu = Eigen::Matrix3d::Identity();
  const bool imu = !o.imu_csv.empty() || !o.imu_topic.empty() || !o.imu_bag_topic.empty();
  if (imu && !s.base_from_imu && !participant)
    throw std::runtime_error("imu.frame " + o.imu_frame + ": not " + o.base_frame +
                             " and no URDF gives it; from /tf_static it needs DDS");
  if (!o.trajectory_out.empty())
    s.trajectory.emplace(o.trajectory_out, trajectory_columns({"latency_ms", "iterations", "nvtl", std::string(kStateColumn)}));
  if (participant) {
    auto& p = *participant;
    s.publisher.emplace(p, o.map_frame, o.base_frame, status_name, hardware_id, o.publish_map_to_odom ? o.odom_frame : "",
                        o.publish_tf);
    s.initialpose_reader = p.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
        "/initialpose", transport::Qos::system_default(),
        [impl = impl_.get()](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo&) {
          std::lock_guard lock(impl->pending_mutex);
          Eigen::Matrix<double, 6, 6> covariance;
          for (int i = 0; i < 36; ++i) covariance(i / 6, i % 6) = m.pose().covariance()[static_cast<std::size_t>(i)];
          impl->pending_pose = Impl::GivenPose{transport::to_isometry(m.pose().pose()), covariance};
        });
    if (s.gnss && !o.gnss_topic.empty())
      s.gnss_reader = p.reader<sensor_msgs::msg::NavSatFix>(
          o.gnss_topic, transport::Qos::sensor_data(),
          [impl = impl_.get()](const sensor_msgs::msg::NavSatFix& m, const transport::ReceiveInfo&) {
            const io::msg::NavSatFix fix = detail::from_dds(m);
            std::lock_guard lock(impl->pending_mutex);
            impl->gnss->add(fix);
          });
    if (!o.odometry_topic.empty()) s.odometry_live.emplace(p, o.odometry_topic);
    if (!o.imu_topic.empty()) s.imu_live.emplace(p, o.imu_topic, TwistSource::Imu);
    if (listen_tf || o.needs_tf() || (imu && !s.base_from_imu))
      s.tf_listener = std::make_unique<transport::TransformListener>(p);
  }
}

MatcherSession::~MatcherSession() = default;

const SessionOptions& MatcherSession::options() const { return impl_->options; }
void MatcherSession::set_map(NdtMap map) {
  impl_->localizer.set_map(std::move(map));
  impl_->grid = impl_->grid_of(impl_->localizer.map());
}
void MatcherSession::set_maps(NdtPyramid maps) {
  Impl& s = *impl_;
  s.take_levels(maps.finest().options(), maps.resolutions());
  Impl::BuiltMap b;
  s.arena.execute([&] { b.grid = s.grid_of(maps.finest()); });
  b.maps = std::move(maps);
  s.use(std::move(b));
}
void MatcherSession::build_map(PointView points) { impl_->use(impl_->build(points)); }
void MatcherSession::set_maps_2d(NdtPyramid2d maps) {
  Impl::BuiltMap b;
  b.planar = std::move(maps);
  impl_->use(std::move(b));
}
const NdtMap& MatcherSession::map() const { return impl_->localizer.map(); }
bool MatcherSession::has_map() const { return !impl_->localizer.matcher().empty(); }

void MatcherSession::use_tiles(std::shared_ptr<const io::CompiledMap> map, const TileLoadOptions& options,
                               std::function<void(const NdtMap&)> on_set) {
  Impl& s = *impl_;
  const io::CompiledMapSettings& c = map->settings();
  s.take_levels(c.level_options(c.resolutions.size() - 1), c.resolutions);
  // Where the car will start, as far as the configuration tells.
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  if (const auto configured = s.configured_start()) {
    start = configured->head<2>();
  } else if (!map->tiles().empty()) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const auto& t : map->tiles())
      sum += Eigen::Vector2d((static_cast<double>(t.ix) + 0.5) * c.tile_x, (static_cast<double>(t.iy) + 0.5) * c.tile_y);
    start = sum / static_cast<double>(map->tiles().size());
  }
  // The global search's grid covers the set; it is rebuilt once the car has gone a third of the
  // radius from where it was built (state of the loader's thread alone, after the first set).
  struct GridState {
    std::shared_ptr<const ScoreGrid> grid;
    Eigen::Vector2d center = Eigen::Vector2d::Zero();
  };
  auto grid_state = std::make_shared<GridState>();
  auto built = [&s, grid_state, radius = options.radius_m](TileSet set) {
    Impl::BuiltMap b;
    if (!grid_state->grid || (set.center - grid_state->center).norm() > radius / 3) {
      // On the loader's thread, on it alone, at its priority.
      tbb::task_arena alone(1, 1);
      alone.execute([&] { grid_state->grid = s.grid_of(set.maps.finest()); });
      grid_state->center = set.center;
    }
    b.grid = grid_state->grid;
    b.maps = std::move(set.maps);
    return b;
  };
  TileLoadOptions loading = options;
  loading.kdtree = s.options.map.kdtree;
  s.tiles = std::make_unique<TileLoader>(std::move(map), loading, [&s, built, on_set](TileSet set) {
    Impl::BuiltMap b = built(std::move(set));
    if (on_set) on_set(b.maps.finest());
    std::lock_guard lock(s.pending_mutex);
    s.pending_map = std::move(b);
  });
  Impl::BuiltMap first = built(s.tiles->load_now(start));
  if (on_set) on_set(first.maps.finest());
  s.use(std::move(first));
  std::fprintf(stderr, "%s: %zu tiles of %zu held around (%.0f, %.0f), %zu voxels\n", s.log_name.c_str(),
               s.tiles->statistics().tiles_held, s.tiles->map().tiles().size(), start.x(), start.y(),
               s.localizer.map().size());
}

std::optional<TileLoaderStatistics> MatcherSession::tile_statistics() const {
  if (!impl_->tiles) return std::nullopt;
  return impl_->tiles->statistics();
}
const SessionStatistics& MatcherSession::statistics() const { return impl_->stats; }
const Localizer& MatcherSession::localizer() const { return impl_->localizer; }
transport::TransformListener* MatcherSession::transforms() { return impl_->tf_listener.get(); }

void MatcherSession::offer_map(PointCloud points) {
  Impl& s = *impl_;
  std::lock_guard lock(s.build_mutex);
  if (!s.builder.joinable()) s.builder = std::thread([&s] { s.build_maps(); });
  s.to_build = std::move(points);
  s.build_wanted.notify_one();
}

void MatcherSession::offer_initial_pose(const Eigen::Isometry3d& pose,
                                        const std::optional<Eigen::Matrix<double, 6, 6>>& covariance) {
  std::lock_guard lock(impl_->pending_mutex);
  impl_->pending_pose = Impl::GivenPose{pose, covariance};
}

std::optional<Eigen::Vector3d> MatcherSession::position() const {
  Impl& s = *impl_;
  if (s.localizer.initialized()) return s.localizer.pose().translation();
  {
    std::lock_guard lock(s.pending_mutex);
    if (s.pending_pose) return s.pending_pose->pose.translation();
  }
  return s.configured_start();
}

void MatcherSession::listen_current_pose() {
  Impl& s = *impl_;
  if (!s.participant) return;
  s.current_pose_reader = s.participant->reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      "/current_pose", transport::Qos::system_default(),
      [impl = impl_.get()](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo&) {
        if (impl->has_pose) return;
        std::lock_guard lock(impl->pending_mutex);
        impl->pending_pose = Impl::GivenPose{transport::to_isometry(m.pose().pose()), std::nullopt};
      });
}

std::optional<Twist> MatcherSession::Impl::measured_motion(double start, double end,
                                                           std::optional<Eigen::Isometry3d>& odom_from_base) {
  const auto wait = std::chrono::duration<double, std::milli>(options.odometry_wait_ms);
  // From the last pose (or the scan's first firing, if later) to the scan's last firing.
  const double from = std::min(localizer.stamp(), start);
  std::optional<Twist> wheel;
  // Over a gap of scans (the sensor stopped, a scan lost) the mean twist would be taken as
  // constant through whatever curves the gap held: the wheels' dead reckoning instead, as the one
  // twist that integrates to it (the gyro's mean would undo that).
  const bool long_span = end - from > kLongSpan;
  const auto dead_reckoned = [&](const std::optional<Eigen::Isometry3d>& m) -> std::optional<Twist> {
    if (!m) return std::nullopt;
    return twist_between(Eigen::Isometry3d::Identity(), *m, end - from);
  };
  if (odometry_replay && localizer.initialized())
    wheel = long_span ? dead_reckoned(odometry_replay->motion(from, end)) : odometry_replay->mean_twist(from, end);
  // The prediction wants the motion up to this scan: wait a little for it - once there is a pose
  // to predict from (before, the scan is not matched and would only wait).
  const bool predicting = localizer.initialized();
  if (odometry_live && predicting) {
    odometry_live->wait_past(end, wait);
    wheel = long_span ? dead_reckoned(odometry_live->motion(from, end)) : odometry_live->mean_twist(from, end);
  }
  if (long_span && wheel && !options.odometry_from_tf) return wheel;
  if (tf_listener && (options.odometry_from_tf || options.publish_map_to_odom)) {
    odom_from_base = predicting ? tf_listener->wait_for(options.odom_frame, options.base_frame, end, wait)
                                : tf_listener->lookup(options.odom_frame, options.base_frame, end);
    if (options.odometry_from_tf && odom_from_base && localizer.initialized())
      if (const auto before = tf_listener->lookup(options.odom_frame, options.base_frame, from); before && end - from > 1e-3)
        wheel = twist_between(*before, *odom_from_base, end - from);
  }
  if (!localizer.initialized() || (!imu_replay && !imu_live)) return wheel;
  // The gyro's rotation, with the wheels' (or the constant-velocity model's) translation.
  if (!base_from_imu && tf_listener)
    if (const auto t = tf_listener->lookup(options.base_frame, options.imu_frame, 0)) base_from_imu = t->linear();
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

const ScanRecord& MatcherSession::skip(std::uint64_t sequence, double end, std::string reason) {
  ScanRecord& r = impl_->record;
  r = ScanRecord{};
  r.sequence = sequence, r.stamp = end, r.skipped = std::move(reason);
  impl_->stats.skipped[r.skipped]++;
  r.skipped_in_a_row = ++impl_->not_good_in_a_row;
  return r;
}

const ScanRecord& MatcherSession::process(std::uint64_t sequence, double start, double end,
                                          std::span<const Eigen::Vector3f> points, std::span<const float> dt,
                                          Clock::time_point received) {
  try {
    return match(sequence, start, end, points, dt, received);
  } catch (const std::exception& e) {
    // One scan's failure is not the session's: the next scan is matched as if this one had not come.
    if (impl_->failure_said != e.what()) {
      std::fprintf(stderr, "%s: a scan at %.3f failed: %s\n", impl_->log_name.c_str(), end, e.what());
      impl_->failure_said = e.what();
    }
    return skip(sequence, end, kFailedScan);
  }
}

const ScanRecord& MatcherSession::match(std::uint64_t sequence, double start, double end,
                                        std::span<const Eigen::Vector3f> points, std::span<const float> dt,
                                        Clock::time_point received) {
  Impl& s = *impl_;
  const SessionOptions& o = s.options;
  Localizer& localizer = s.localizer;
  // The tile loader works in the gaps between scans.
  struct Matching {
    TileLoader* loader;
    explicit Matching(TileLoader* l) : loader(l) {
      if (loader) loader->matching(true);
    }
    ~Matching() {
      if (loader) loader->matching(false);
    }
  } matching(s.tiles.get());
  if (s.latest_end && end < *s.latest_end) {
    if (*s.latest_end - end <= kLateScan) return skip(sequence, end, "older than the last scan");
    s.start_again(end);
  }
  s.latest_end = end;
  ScanRecord& r = s.record;
  r = ScanRecord{};
  r.sequence = sequence;
  r.stamp = end;
  r.points = points.size();
  {
    std::lock_guard lock(s.pending_mutex);
    // A new tile set is the same map around the car: a search under way goes on.
    const bool restart = (s.pending_map && !s.tiles) || s.pending_pose;
    if (s.pending_map) s.use(std::move(*s.pending_map)), s.pending_map.reset();
    if (s.pending_pose) {
      // Matched from there first; what a covariance allows is searched if that fails.
      localizer.set_initial_pose(end, s.pending_pose->pose);
      // The monitor goes on: a given pose the scans then move off is a jump the wheels did not make.
      s.given_area.reset();
      if (s.pending_pose->covariance) s.given_area = prior_around(s.pending_pose->pose, *s.pending_pose->covariance, o.global);
      s.good_stamp = end;
      s.pending_pose.reset();
    }
    if (restart && s.searching) s.search->cancel(), s.searching = false;
    if (s.gnss)
      for (; s.next_fix < s.gnss_fixes.size() && from_ns(s.gnss_fixes[s.next_fix].header.stamp_ns) <= end; ++s.next_fix)
        s.gnss->add(s.gnss_fixes[s.next_fix]);
  }
  if (!s.searching) ++s.search_epoch;  // what a search finds from here on is this loss's
  if (s.search && s.searching)
    if (const auto found = s.search->take(s.search_epoch)) {
      if (found->global)
        localizer.place(found->stamp, found->predicted, found->match.pose), s.good_stamp = found->stamp;
      else
        localizer.relocalize(found->stamp, found->predicted, found->match);
    }
  if (s.search)
    if (const auto report = s.search->take_report()) s.say_global(*report);
  if (!localizer.initialized()) {
    if (o.initial_pose)
      localizer.set_initial_pose(end, pose_from_vector(*o.initial_pose)), s.good_stamp = end;
    else if (o.initial_pose_from_ground_truth) {
      if (const auto p = pose_at(s.ground_truth, end, 0.5, kSameStamp)) localizer.set_initial_pose(end, *p), s.good_stamp = end;
    } else if (s.gnss) {
      if (const auto p = s.gnss_start_pose(end)) localizer.set_initial_pose(end, *p), s.good_stamp = end;
    }
  }
  if (localizer.matcher().empty()) return skip(sequence, end, "no map yet");
  // Deskew (to the scan's last firing), downsample and match: the localizer's.
  const auto match_start = Clock::now();
  r.sensor_delay_ms = ms_between(received, match_start);
  std::optional<Eigen::Isometry3d> odom_from_base;
  const std::optional<Twist> measured = s.measured_motion(start, end, odom_from_base);
  const bool wheels = s.odometry_replay || s.odometry_live || o.odometry_from_tf;  // dead reckoning to check against
  Localization l;
  // A scan that came with no pose to start from has none to report, even if a search placed the
  // localizer while it was matched: the next scan is the first with a pose.
  const bool had_pose = localizer.initialized();
  s.arena.execute([&] { l = localizer.process(end, points, dt, measured); });
  s.has_pose = localizer.initialized();
  const std::vector<Eigen::Vector3f>& filtered = localizer.matched_points();
  // A search: the global one (no pose yet, placed nowhere for long, a given area), else the local one.
  const std::optional<GlobalSearchPrior> global = s.global_wanted(end, l);
  if (s.search) {
    const bool wanted = l.search_wanted || global;
    if (global)
      s.search->offer_global(s.search_epoch, end, l.prediction, filtered, localizer.shared_maps(), s.grid, *global,
                             s.search_options());
    else if (l.search_wanted)
      s.search->offer(s.search_epoch, end, l.prediction, filtered, localizer.shared_maps());
    if (s.searching && !wanted) s.search->cancel();
    s.searching = wanted;
  } else if (global) {
    s.global_inline(end, l, *global);
  }
  if (l.good) s.good_stamp = end, s.given_area.reset();
  if (global && !localizer.initialized()) l.reason = "searching the map";
  r.filtered = filtered.size();
  r.match_ms = ms_between(match_start, Clock::now());
  r.pose = l.pose;
  r.state = l.state;
  r.good = l.good;
  r.reason = l.reason;
  r.nvtl = l.ndt.nvtl;
  r.transform_probability = l.ndt.transform_probability;
  r.fit = l.ndt.fit;
  r.coverage = coverage(l.ndt);
  r.sharpness = l.ndt.sharpness;
  r.contrast = l.ndt.contrast;
  r.iterations = l.ndt.iterations;
  r.oscillations = l.ndt.oscillations;
  r.matched = l.ndt.matched_points;
  r.starts = l.starts;
  r.searching = l.search_wanted;
  r.prediction = l.prediction;
  r.covariance = l.covariance;
  r.matched_points = filtered;
  if (s.publisher && had_pose) s.publisher->publish(end, l, filtered, odom_from_base);
  r.latency_ms = ms_between(received, Clock::now());
  s.monitor(r, had_pose, wheels ? measured : std::nullopt);
  if (s.publisher) s.publisher->publish_status(r, s.status_text);
  if (!s.ground_truth.poses.empty() && had_pose)
    if (const auto truth = pose_at(s.ground_truth, end, 0.5, kSameStamp)) {
      r.error_m = (truth->translation() - l.pose.translation()).norm();
      r.error_deg = Eigen::AngleAxisd(truth->linear().transpose() * l.pose.linear()).angle() * 180 / M_PI;
    }

  SessionStatistics& st = s.stats;
  if (st.processed == 0) st.first_stamp = end;
  st.last_stamp = end;
  ++st.processed;
  if (r.latency_ms > o.deadline_ms) ++st.late;
  if (r.good) ++st.good;
  if (r.state == TrackingState::Lost && !r.good) ++st.lost;
  if (r.state == TrackingState::Initializing) ++st.initializing;
  st.latency_ms.add(r.latency_ms);
  if (r.good && r.error_m) st.max_tracked_error_m = std::max(st.max_tracked_error_m, *r.error_m);
  st.monitors.add(r);
  if (s.tiles) {
    if (s.tiles->loading()) st.latency_while_tiles_load_ms.add(r.latency_ms);
    // Where the car is and where it goes: the next set is put together when it has moved far enough.
    if (r.good) s.tiles->update(l.pose.translation().head<2>(), (l.pose.linear() * localizer.twist().linear).head<2>());
    if (o.wait_for_tiles) s.tiles->matching(false), s.tiles->wait();
  }
  if (s.trajectory && had_pose) {
    const Eigen::Matrix<double, 6, 6>& P = l.covariance;
    const double extra[] = {r.latency_ms, static_cast<double>(r.iterations), r.nvtl, static_cast<double>(r.state),
                            P(0, 0), P(0, 1), P(1, 1), P(5, 5)};
    stream_pose(*s.trajectory, s.log_name, end, l.pose, extra);
    st.trajectory_lost = s.trajectory->lost();
  }
  return r;
}

}  // namespace ndtloc::runtime
