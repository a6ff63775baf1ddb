// One scan matcher's session, the daemon's and the ndt_scanmatcher node's alike: the Localizer, the
// initial pose (configured, from the ground truth, /initialpose, and /current_pose while none is
// held), the map (set at the start, or offered at any time, built off the matching thread and swapped
// in between scans), the motion sources (wheel odometry from a CSV, a topic or /tf; a gyro from a CSV
// or a topic), publication (/localized_pose, /tf, /scan_matched_pointcloud, /ndt_status) and the
// estimate's bookkeeping: streamed to its file and kept as running statistics, so nothing grows with
// running time. The daemon and the node only wire it to their inputs.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/error_ellipse.hpp"
#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/point_view.hpp"
#include "ndtloc/core/pose_instability.hpp"
#include "ndtloc/core/running_statistics.hpp"
#include "ndtloc/runtime/matcher_diagnostics.hpp"
#include "ndtloc/runtime/session_options.hpp"
#include "ndtloc/runtime/tile_loader.hpp"

namespace ndtloc::transport {
class Participant;
class TransformListener;
}  // namespace ndtloc::transport

namespace ndtloc::runtime {

struct ScanRecord {
  std::uint64_t sequence = 0;
  double stamp = 0;                 // the scan's last firing: the pose's time
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  TrackingState state = TrackingState::Initializing;
  bool good = false;
  std::string_view reason;
  double nvtl = 0, transform_probability = 0;
  double fit = 0, sharpness = 0, contrast = 0, coverage = 0;  // the match's (match_quality.hpp; contrast NaN: not rated)
  int iterations = 0, starts = 0;
  int oscillations = 0;             // the match's long steps that turned back
  std::size_t matched = 0;          // the match's points that found a voxel
  bool searching = false;           // lost: the pose is the prediction, a search runs off the matching path
  std::size_t points = 0, filtered = 0;
  double latency_ms = 0;            // from the scan's last packet (or message) to its pose being published
  double match_ms = 0;
  std::optional<double> error_m, error_deg;  // against the ground truth, when there is one
  std::string skipped;              // not matched, and why (no map yet, no pose to start from, ...)
  Eigen::Isometry3d prediction = Eigen::Isometry3d::Identity();  // where the match started
  // The pose's covariance as /localized_pose has it (x, y, z, rotations about x, y, z): the match's
  // Laplace approximation when good, grown with the time since the last good one when not.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  std::span<const Eigen::Vector3f> matched_points;  // the scan as matched (base_link); valid until the next scan
  // What the monitors make of it (matcher_diagnostics.hpp), as /diagnostics says it.
  double sensor_delay_ms = 0;       // from the scan's last data in to its matching starting
  std::uint64_t skipped_in_a_row = 0;  // scans not matched well in a row, this one included
  std::optional<double> distance_since_map_m;  // moved since the map (tile set) last changed
  ErrorEllipse ellipse;             // of `covariance`, at diagnostics.ellipse_scale sigmas
  std::optional<InstabilityCheck> instability;  // with wheel odometry, once a window is held
  MatcherVerdict verdict;
};

// Running counts of a session: constant memory however long it runs.
struct SessionStatistics {
  std::uint64_t processed = 0, late = 0, good = 0, lost = 0, initializing = 0;
  std::map<std::string, std::uint64_t> skipped;  // scans not matched, by reason
  RunningStatistics latency_ms;
  double max_tracked_error_m = 0;   // the worst error of a scan reported as good (with a ground truth)
  double first_stamp = 0, last_stamp = 0;  // of the processed scans
  RunningStatistics latency_while_tiles_load_ms;  // scans matched while a tile set was being put together
  std::uint64_t clock_jumps = 0;  // scans more than a second older than the newest: started again
  std::uint64_t trajectory_lost = 0;  // poses the trajectory file did not take (its disk full)
  MonitorCounts monitors;             // the diagnostics' verdicts
};

// The skipped-scan reason of a scan whose matching threw (one key, whatever the error said: the
// statistics do not grow with the messages of a daemon that runs for months).
inline constexpr const char* kFailedScan = "its matching failed";

class MatcherSession {
 public:
  using Clock = std::chrono::steady_clock;

  // Everything it runs in parallel (deskew, downsampling, NDT, map builds) stays within
  // options.threads (0: all cores). `participant` null: nothing is published and no topic is read. `status_name` and `hardware_id`
  // name the DiagnosticStatus. `base_from_imu`: the gyro's axes in base_link when the caller knows
  // them (a URDF); else base_link's own for an IMU without a frame, or looked up on /tf_static.
  // `listen_tf`: keep a /tf listener even if the options alone need none (the daemon's mount from
  // /tf_static). Throws std::runtime_error for what it cannot set up (a CSV that does not read, an
  // IMU frame nothing can give).
  MatcherSession(SessionOptions options, transport::Participant* participant, const std::string& status_name,
                 const std::string& hardware_id = "", std::optional<Eigen::Matrix3d> base_from_imu = std::nullopt,
                 bool listen_tf = false);
  ~MatcherSession();
  MatcherSession(const MatcherSession&) = delete;
  MatcherSession& operator=(const MatcherSession&) = delete;

  const SessionOptions& options() const;
  // The map, set before matching starts: given, or built here (within the session's threads).
  void set_map(NdtMap map);
  void set_maps(NdtPyramid maps);  // levels built before (a compiled map's), coarsest first
  void build_map(PointView points);
  // A new map's points from any thread (a /map message): built on the session's own thread, swapped
  // in before the next scan once built; a newer offer replaces one not yet built.
  void offer_map(PointCloud points);
  // ndt.mode: 2d - planar levels made elsewhere (an occupancy map's), coarsest first; build_map and
  // offer_map make them from a 3-D map's slice (map.z_min .. map.z_max) themselves.
  void set_maps_2d(NdtPyramid2d maps);
  const NdtMap& map() const;  // the finest 3-D level (empty in 2-D mode)
  bool has_map() const;       // a map to match in, 3-D or 2-D
  // A compiled map's tiles around the vehicle (TileLoader), instead of one map: the first set now,
  // around the configured start (the initial pose, the ground truth's first pose; else the middle
  // of the map), the next ones put together off the matching thread as the car moves and swapped
  // in before a scan. The session's map resolutions become the compiled map's levels. `on_set` is
  // called with each set's finest map (the first on this thread, the next on the loader's), for
  // /map.
  void use_tiles(std::shared_ptr<const io::CompiledMap> map, const TileLoadOptions& options,
                 std::function<void(const NdtMap&)> on_set = {});
  // The loader's counts, when tiles are in use.
  std::optional<TileLoaderStatistics> tile_statistics() const;
  // A pose to (re)start from, from any thread (/initialpose does this): taken before the next scan.
  // With a covariance, a failed match there is followed by a global search within it.
  void offer_initial_pose(const Eigen::Isometry3d& pose,
                          const std::optional<Eigen::Matrix<double, 6, 6>>& covariance = std::nullopt);
  // Also take /current_pose (GNSS, another localizer) as a starting guess while no pose is held.
  void listen_current_pose();
  // The /tf listener, when there is one.
  transport::TransformListener* transforms();

  // Matches one scan on the matcher's thread: base_link points measured at `end` + dt[i] (dt empty:
  // no deskew), the first firing at `start`, its last data in at `received`. Publishes what it found
  // and records it. The record (and its matched points) is valid until the next call. A scan whose
  // matching throws is skipped under kFailedScan (the error said on stderr), and the session goes on.
  const ScanRecord& process(std::uint64_t sequence, double start, double end, std::span<const Eigen::Vector3f> points,
                            std::span<const float> dt, Clock::time_point received);
  // A scan that cannot be matched (its caller lacks what it needs, e.g. the sensor's mount): counted
  // under `reason`.
  const ScanRecord& skip(std::uint64_t sequence, double end, std::string reason);
  const SessionStatistics& statistics() const;
  const Localizer& localizer() const;
  // Where the vehicle is believed to be, for what loads the map around it: the pose held (matched,
  // or given and waiting for a map to match in), else one given and not yet taken, else where the
  // configuration says it starts; nullopt when nothing tells. The matching thread's.
  std::optional<Eigen::Vector3d> position() const;

 private:
  const ScanRecord& match(std::uint64_t sequence, double start, double end, std::span<const Eigen::Vector3f> points,
                          std::span<const float> dt, Clock::time_point received);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::runtime
