// What one scan matcher is configured with, the daemon's and the ndt_scanmatcher node's alike: one
// schema with one set of names and defaults. The daemon's YAML file and the node's ROS parameters
// (nested maps under ros__parameters, i.e. dotted names such as ndt.step_size) read the same
// sections: map (resolution), frames (map, odom, base_link, publish_tf), odometry, imu,
// initial_pose, ground_truth, ndt, localizer, realtime, output (trajectory).
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_map_2d.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/runtime/gnss_start.hpp"
#include "ndtloc/runtime/matcher_diagnostics.hpp"

namespace ndtloc::runtime {

// The most a match may move the pose in one iteration (metres): the engine's guard against a step
// thrown off by a bad scan, the same for every matcher.
inline constexpr double kMaxCorrection = 5.0;

// Global localization (core's global_search): `initial_pose: search`, a loss that lasts, a rough
// /initialpose, a GNSS disk.
struct GlobalSearchSettings {
  bool enabled = true;                   // global_search.enabled: the coarse grid is built with the map
  GlobalSearchOptions search = [] {
    GlobalSearchOptions g;
    g.budget_ms = 1500;
    return g;
  }();                                   // min_fit, min_sharpness: the localizer's
  ScoreGridOptions grid;
  double after_lost_s = 10;              // lost this long: search the whole map (0: never)
  // What a pose found in the whole map must fit (match_quality.hpp), with nothing to hold it to: no
  // prediction, and (at a start) no good match yet to calibrate the bar. The demo town mirrored and
  // turned 90 degrees fits 0.84-0.88 there, the town's right poses ~1.15; real scans' right poses
  // 0.77-1.0 (KAIST03), so a real start by search needs a clear view. Searches around a prediction
  // use the localizer's bars.
  double min_fit = 0.9;
  double every_s = 1.0;                  // inline (no background search): one query per this much data time
  double min_radius = 5;                 // /initialpose, GNSS: within max(3 sigma, this) metres ...
  double min_yaw_deg = 30;               // ... and max(3 sigma, this) degrees of its heading
};

struct SessionOptions {
  NdtMapOptions map;                     // map.resolution
  // ndt.mode: 2d - a single-plane scanner (sensor_msgs/LaserScan) matched with the 2-D NDT in a
  // planar map of map.cell cells (map.overlapping: Biber and Straßer's four grids), made from an
  // occupancy map or from the points of a 3-D map with map.z_min <= z <= map.z_max. The search
  // runs inline, and there is no global search (initial_pose: search is refused).
  bool planar_2d = false;
  NdtMap2dOptions map_2d;
  // map.cells: the 2-D levels matched coarse to fine (map.cell is always the finest); empty: 8, 4
  // and 2 times map.cell, and it (0.5 m: 4, 2, 1, 0.5 - the levels that brought 0.5 m / 10 degree
  // offsets back on the indoor and street scenes, where two levels did not in the street).
  std::vector<double> map_cells;
  double map_z_min = -std::numeric_limits<double>::infinity(), map_z_max = std::numeric_limits<double>::infinity();
  // map.resolutions: the levels matched coarse to fine (map.resolution is always the finest);
  // empty: 4 and 2 times map.resolution, and it.
  std::vector<double> map_resolutions;
  GlobalSearchSettings global;
  // ndt.*, localizer.*; ndt.threads comes from `threads` when the session starts.
  // A real-time matcher searches off the matching path (localizer.background_search).
  LocalizerOptions localizer = [] {
    LocalizerOptions l;
    l.ndt.max_correction = kMaxCorrection;
    l.background_search = true;
    return l;
  }();

  // REP-105 frames.
  std::string map_frame = "map", odom_frame = "odom", base_frame = "base_link", sensor_frame = "velodyne";
  // /tf carries map -> odom instead of map -> base_link: an odometry source owns odom -> base_link.
  bool publish_map_to_odom = false;
  // No /tf from the matcher at all (frames.publish_tf: none): a fusion filter owns the frames.
  bool publish_tf = true;

  std::string odometry_csv;              // t,speed,yaw_rate (as `ndtloc sim drive` writes): replayed
  std::string odometry_topic;            // nav_msgs/Odometry (twist in base_link): live
  std::string odometry_bag, odometry_bag_topic;  // nav_msgs/Odometry from a recording: replayed
  bool odometry_from_tf = false;         // odom -> base_link on /tf (a wheel-odometry node's)
  double odometry_wait_ms = 50;          // live odometry: how long a scan waits for the samples covering it
  // A gyro: its angular velocity over each scan predicts and deskews the rotation (the linear part
  // stays the wheel odometry's, or the constant-velocity model's).
  std::string imu_csv;                   // as `ndtloc sim drive` writes it: replayed
  std::string imu_topic;                 // sensor_msgs/Imu: live
  std::string imu_bag, imu_bag_topic;    // sensor_msgs/Imu from a recording: replayed
  std::string imu_frame;                 // the gyro's frame (default base_link); else from the URDF or /tf_static

  std::optional<Vector6d> initial_pose;  // x y z (m) roll pitch yaw (rad)
  bool initial_pose_from_ground_truth = false;
  bool initial_pose_search = false;      // initial_pose: search - the global search on the first scans
  // initial_pose: gnss - from the fixes of the gnss section (GnssStart) and the map's datum.
  bool initial_pose_from_gnss = false;
  std::string gnss_csv;                  // as `ndtloc sim drive` writes it: replayed
  std::string gnss_topic;                // sensor_msgs/NavSatFix: live
  std::string gnss_bag, gnss_bag_topic;  // sensor_msgs/NavSatFix from a recording: replayed
  std::string gnss_datum;                // the map's MAP.datum.yaml (the daemon: beside its map by default)
  GnssStartOptions gnss_start;
  std::string ground_truth;              // TUM, to report errors against (optional)

  // Tiles: a scan that asks for a new set waits for it (the daemon's replay as fast as possible,
  // which has no deadline and must be the same on every machine).
  bool wait_for_tiles = false;
  std::size_t queue = 2;                 // scans waiting for the matcher; the oldest goes when full
  double deadline_ms = 100;              // a scan whose match finishes later is counted late
  DiagnosticsOptions diagnostics;        // the limits /diagnostics judges each scan by
  int threads = 2;                       // NDT threads

  std::string trajectory_out;            // TUM with latency_ms, iterations, nvtl, state columns, streamed

  // The pyramid's resolutions, coarsest first, map.resolution last; the 2-D levels likewise.
  std::vector<double> pyramid() const;
  std::vector<double> pyramid_2d() const;
  // Whether /tf must be listened to for these options.
  bool needs_tf() const { return publish_map_to_odom || odometry_from_tf; }
};

}  // namespace ndtloc::runtime
