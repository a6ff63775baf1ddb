#include "ndtloc/runtime/run_config.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "config_reader.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/runtime/map_datum.hpp"
#include "ros_parameters_impl.hpp"

namespace ndtloc::runtime {

using detail::Reader;

Vector6d pose_vector_from_degrees(std::span<const double> v) {
  Vector6d p;
  p << v[0], v[1], v[2], v[3] * M_PI / 180, v[4] * M_PI / 180, v[5] * M_PI / 180;
  return p;
}

Eigen::Isometry3d read_extrinsics(const std::string& path, std::string* child_frame) {
  YAML::Node n;
  try {
    n = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  std::vector<double> v;
  for (const char* key : {"x", "y", "z", "roll", "pitch", "yaw"}) {
    try {
      v.push_back(n[key] ? n[key].as<double>() : 0.0);
    } catch (const YAML::Exception&) {
      throw std::runtime_error(path + ": '" + key + "' is not a number");
    }
  }
  if (child_frame && n["child_frame"]) *child_frame = n["child_frame"].as<std::string>();
  return pose_from_vector(pose_vector_from_degrees(v));
}

std::vector<double> SessionOptions::pyramid() const {
  std::vector<double> r = map_resolutions;
  if (r.empty()) r = {4 * map.resolution, 2 * map.resolution};
  r.push_back(map.resolution);
  return pyramid_levels(r);
}

std::vector<double> SessionOptions::pyramid_2d() const {
  std::vector<double> r = map_cells;
  if (r.empty()) r = {8 * map_2d.cell, 4 * map_2d.cell, 2 * map_2d.cell};
  r.push_back(map_2d.cell);
  return pyramid_levels(r);
}

namespace detail {

void read_session_sections(const YAML::Node& root, const Reader& r, SessionOptions& c) {
  if (const YAML::Node map = root["map"]) {
    r.get(map, "map", "resolution", c.map.resolution);
    if (!(c.map.resolution > 0)) r.fail("map.resolution", "must be positive");
    r.get(map, "map", "resolutions", c.map_resolutions);
    for (const double v : c.map_resolutions)
      if (!(v >= c.map.resolution)) r.fail("map.resolutions", "every level is at least map.resolution (the finest)");
    r.get(map, "map", "cell", c.map_2d.cell);
    if (!(c.map_2d.cell > 0)) r.fail("map.cell", "must be positive");
    r.get(map, "map", "overlapping", c.map_2d.overlapping);
    r.get(map, "map", "cells", c.map_cells);
    for (const double v : c.map_cells)
      if (!(v >= c.map_2d.cell)) r.fail("map.cells", "every level is at least map.cell (the finest)");
    r.get(map, "map", "z_min", c.map_z_min);
    r.get(map, "map", "z_max", c.map_z_max);
    if (!(c.map_z_min <= c.map_z_max)) r.fail("map.z_max", "must be at least map.z_min");
  }
  if (const YAML::Node g = root["global_search"]) {
    GlobalSearchSettings& o = c.global;
    r.only(g, "global_search", {"enabled", "budget_ms", "after_lost_s", "every_s", "min_radius", "min_yaw_deg",
                                "max_ambiguity", "min_fit", "candidates", "cell", "band_low", "band_high"});
    r.get(g, "global_search", "enabled", o.enabled);
    r.get(g, "global_search", "budget_ms", o.search.budget_ms);
    r.get(g, "global_search", "after_lost_s", o.after_lost_s);
    r.get(g, "global_search", "every_s", o.every_s);
    r.get(g, "global_search", "min_radius", o.min_radius);
    r.get(g, "global_search", "min_yaw_deg", o.min_yaw_deg);
    r.get(g, "global_search", "max_ambiguity", o.search.max_ambiguity);
    r.get(g, "global_search", "min_fit", o.min_fit);
    r.get(g, "global_search", "candidates", o.search.candidates);
    r.get(g, "global_search", "cell", o.grid.cell);
    r.get(g, "global_search", "band_low", o.grid.band.low);
    r.get(g, "global_search", "band_high", o.grid.band.high);
    if (!(o.grid.cell > 0)) r.fail("global_search.cell", "must be positive");
    if (!(o.grid.band.high > o.grid.band.low)) r.fail("global_search.band_high", "must be above band_low");
    if (o.search.candidates < 1) r.fail("global_search.candidates", "must be at least 1");
  }
  if (const YAML::Node f = root["frames"]) {
    r.get(f, "frames", "map", c.map_frame);
    r.get(f, "frames", "odom", c.odom_frame);
    r.get(f, "frames", "base_link", c.base_frame);
    r.get(f, "frames", "sensor", c.sensor_frame);
    std::string publish;
    r.get(f, "frames", "publish_tf", publish);
    if (!publish.empty() && publish != "map_to_base_link" && publish != "map_to_odom" && publish != "none")
      r.fail("frames.publish_tf", "map_to_base_link, map_to_odom or none");
    c.publish_map_to_odom = publish == "map_to_odom";
    c.publish_tf = publish != "none";
  }
  r.path(root, "", "ground_truth", c.ground_truth);
  if (const YAML::Node o = root["odometry"]) {
    r.path(o, "odometry", "csv", c.odometry_csv);
    r.get(o, "odometry", "topic", c.odometry_topic);
    r.get(o, "odometry", "tf", c.odometry_from_tf);
    r.get(o, "odometry", "wait_ms", c.odometry_wait_ms);
    r.path(o, "odometry", "bag", c.odometry_bag);
    r.get(o, "odometry", "bag_topic", c.odometry_bag_topic);
    if (int{!c.odometry_csv.empty()} + int{!c.odometry_topic.empty()} + int{c.odometry_from_tf} + int{!c.odometry_bag_topic.empty()} != 1)
      r.fail("odometry", "give one of csv, topic, bag_topic or tf: true");
  }
  if (const YAML::Node i = root["imu"]) {
    r.path(i, "imu", "csv", c.imu_csv);
    r.get(i, "imu", "topic", c.imu_topic);
    r.get(i, "imu", "frame", c.imu_frame);
    r.path(i, "imu", "bag", c.imu_bag);
    r.get(i, "imu", "bag_topic", c.imu_bag_topic);
    if (int{!c.imu_csv.empty()} + int{!c.imu_topic.empty()} + int{!c.imu_bag_topic.empty()} != 1)
      r.fail("imu", "give one of csv, topic or bag_topic");
  }
  if (const YAML::Node i = root["initial_pose"]) {
    if (i.IsScalar() && i.as<std::string>() == "ground_truth") {
      c.initial_pose_from_ground_truth = true;
      if (c.ground_truth.empty()) r.fail("initial_pose", "'ground_truth' needs a ground_truth file");
    } else if (i.IsScalar() && i.as<std::string>() == "search") {
      c.initial_pose_search = true;
    } else if (i.IsScalar() && i.as<std::string>() == "gnss") {
      c.initial_pose_from_gnss = true;
      if (!root["gnss"]) r.fail("initial_pose", "'gnss' needs a gnss section (csv: FILE or topic: /fix)");
    } else {
      std::vector<double> v;
      r.get(root, "", "initial_pose", v);
      if (v.size() != 6) r.fail("initial_pose", "is [x, y, z, roll, pitch, yaw] (metres, degrees), ground_truth, search or gnss");
      c.initial_pose = pose_vector_from_degrees(v);
    }
  }
  if (const YAML::Node g = root["gnss"]) {
    r.path(g, "gnss", "csv", c.gnss_csv);
    r.get(g, "gnss", "topic", c.gnss_topic);
    r.path(g, "gnss", "bag", c.gnss_bag);
    r.get(g, "gnss", "bag_topic", c.gnss_bag_topic);
    r.path(g, "gnss", "datum", c.gnss_datum);
    r.get(g, "gnss", "max_sigma", c.gnss_start.max_sigma);
    r.get(g, "gnss", "min_track", c.gnss_start.min_track);
    r.get(g, "gnss", "max_track_s", c.gnss_start.max_track_s);
    if (int{!c.gnss_csv.empty()} + int{!c.gnss_topic.empty()} + int{!c.gnss_bag_topic.empty()} != 1)
      r.fail("gnss", "give one of csv, topic or bag_topic");
    if (!(c.gnss_start.min_track > 0)) r.fail("gnss.min_track", "must be positive");
  }
  NdtOptions& ndt = c.localizer.ndt;
  if (const YAML::Node n = root["ndt"]) {
    std::string mode = c.planar_2d ? "2d" : "3d";
    r.get(n, "ndt", "mode", mode);
    if (mode != "2d" && mode != "3d") r.fail("ndt.mode", "'" + mode + "' is not 3d or 2d");
    c.planar_2d = mode == "2d";
    // The 2-D score's own limits (localizer.min_nvtl and max_sigma_ratio override them).
    if (c.planar_2d) use_planar_limits(c.localizer);
    r.get(n, "ndt", "step_size", ndt.step_size);
    r.get(n, "ndt", "trans_epsilon", ndt.trans_epsilon);
    r.get(n, "ndt", "max_iterations", ndt.max_iterations);
    r.get(n, "ndt", "outlier_ratio", ndt.outlier_ratio);
    r.get(n, "ndt", "threads", c.threads);
    std::string simd(to_string(ndt.simd));
    r.get(n, "ndt", "simd", simd);
    const std::optional<Simd> level = parse_simd(simd);
    if (!level) r.fail("ndt.simd", "'" + simd + "' is not one of auto, baseline, avx2, avx512");
    ndt.simd = *level;
  }
  if (const YAML::Node l = root["localizer"]) {
    LocalizerOptions& o = c.localizer;
    r.get(l, "localizer", "min_fit", o.min_fit);
    r.get(l, "localizer", "search_min_fit", o.search_min_fit);
    r.get(l, "localizer", "min_relative_fit", o.min_relative_fit);
    r.get(l, "localizer", "search_min_relative_fit", o.search_min_relative_fit);
    r.get(l, "localizer", "min_sharpness", o.min_sharpness);
    r.get(l, "localizer", "min_contrast", o.min_contrast);
    r.get(l, "localizer", "search_min_relative_sharpness", o.search_min_relative_sharpness);
    r.get(l, "localizer", "search_min_relative_cover", o.search_min_relative_cover);
    r.get(l, "localizer", "max_weak_share", o.max_weak_share);
    r.get(l, "localizer", "jump_gate", o.jump_gate);
    r.get(l, "localizer", "max_extrapolation_sigma", o.max_extrapolation_sigma);
    r.get(l, "localizer", "accel", o.motion.accel);
    r.get(l, "localizer", "yaw_accel", o.motion.yaw_accel);
    r.get(l, "localizer", "vertical_accel", o.motion.vertical_accel);
    r.get(l, "localizer", "match_sigma", o.motion.match_sigma);
    r.get(l, "localizer", "odometry_drift", o.motion.odometry_drift);
    r.get(l, "localizer", "odometry_yaw_drift", o.motion.odometry_yaw_drift);
    r.get(l, "localizer", "min_nvtl", o.min_nvtl);
    r.get(l, "localizer", "max_jump", o.max_jump);
    r.get(l, "localizer", "max_jump_deg", o.max_jump_deg);
    r.get(l, "localizer", "max_sigma_ratio", o.max_sigma_ratio);
    r.get(l, "localizer", "max_sigma", o.max_sigma);
    r.get(l, "localizer", "search_radius", o.search_radius);
    r.get(l, "localizer", "search_yaw_deg", o.search_yaw_deg);
    r.get(l, "localizer", "search_iterations", o.search_iterations);
    r.get(l, "localizer", "background_search", o.background_search);
    std::string covariance(to_string(o.covariance));
    r.get(l, "localizer", "covariance", covariance);
    const std::optional<CovarianceMode> mode = parse_covariance_mode(covariance);
    if (!mode)
      r.fail("localizer.covariance", "'" + covariance + "' is not one of resample, laplace, fixed, multi_ndt, multi_ndt_score");
    o.covariance = *mode;
    r.get(l, "localizer", "fixed_position_sigma", o.fixed_position_sigma);
    r.get(l, "localizer", "fixed_rotation_sigma", o.fixed_rotation_sigma);
    r.get(l, "localizer", "multi_ndt_temperature", o.multi_ndt_temperature);
    if (!(o.multi_ndt_temperature > 0)) r.fail("localizer.multi_ndt_temperature", "must be positive");
    if (!(o.fixed_position_sigma > 0) || !(o.fixed_rotation_sigma > 0))
      r.fail("localizer.fixed_position_sigma", "fixed_position_sigma and fixed_rotation_sigma must be positive (metres, radians)");
    if (!(o.search_min_relative_sharpness >= 0))
      r.fail("localizer.search_min_relative_sharpness", "must not be negative (a share of the session's; 0: off)");
    if (!(o.search_min_relative_cover >= 0))
      r.fail("localizer.search_min_relative_cover", "must not be negative (a share of the session's; 0: off)");
    if (!(o.max_weak_share >= 0))
      r.fail("localizer.max_weak_share", "must not be negative (a share of the prediction's sigma; 0: off)");
    if (!(o.jump_gate > 0)) r.fail("localizer.jump_gate", "must be positive (standard deviations of the prediction)");
    if (!(o.max_extrapolation_sigma > 0)) r.fail("localizer.max_extrapolation_sigma", "must be positive (metres)");
    if (!(o.motion.accel >= 0) || !(o.motion.yaw_accel >= 0) || !(o.motion.vertical_accel >= 0) || !(o.motion.match_sigma > 0))
      r.fail("localizer.accel", "accel, yaw_accel and vertical_accel must not be negative, match_sigma must be positive");
    if (!(o.motion.odometry_drift >= 0) || !(o.motion.odometry_yaw_drift >= 0))
      r.fail("localizer.odometry_drift", "odometry_drift (a share) and odometry_yaw_drift (rad/s) must not be negative");
  }
  if (const YAML::Node t = root["realtime"]) {
    r.get(t, "realtime", "queue", c.queue);
    r.get(t, "realtime", "deadline_ms", c.deadline_ms);
    if (c.queue == 0) r.fail("realtime.queue", "must hold at least one scan");
  }
  if (const YAML::Node d = root["diagnostics"]) {
    DiagnosticsOptions& o = c.diagnostics;
    r.only(d, "diagnostics", {"sensor_delay_warn_ms", "sensor_delay_error_ms", "oscillation_warn", "oscillation_error",
                              "skipped_warn", "skipped_error", "ellipse_warn", "ellipse_error", "ellipse_lateral_warn",
                              "ellipse_lateral_error", "ellipse_scale", "instability_window", "instability_warn_sigmas",
                              "instability_error_sigmas"});
    const auto limits = [&](const char* warn, const char* error, Limits& l) {
      r.get(d, "diagnostics", warn, l.warn);
      r.get(d, "diagnostics", error, l.error);
      if (!(l.warn >= 0) || !(l.error >= l.warn))
        r.fail(std::string("diagnostics.") + warn, std::string(warn) + " must not be negative, and " + error + " not below it");
    };
    limits("sensor_delay_warn_ms", "sensor_delay_error_ms", o.delay_ms);
    limits("oscillation_warn", "oscillation_error", o.oscillations);
    limits("skipped_warn", "skipped_error", o.skipped);
    limits("ellipse_warn", "ellipse_error", o.ellipse_long);
    limits("ellipse_lateral_warn", "ellipse_lateral_error", o.ellipse_lateral);
    r.get(d, "diagnostics", "ellipse_scale", o.ellipse_scale);
    if (!(o.ellipse_scale > 0)) r.fail("diagnostics.ellipse_scale", "must be positive (standard deviations)");
    r.get(d, "diagnostics", "instability_window", o.instability.window);
    if (!(o.instability.window > 0)) r.fail("diagnostics.instability_window", "must be positive (seconds)");
    r.get(d, "diagnostics", "instability_warn_sigmas", o.instability_warn_sigmas);
    r.get(d, "diagnostics", "instability_error_sigmas", o.instability_error_sigmas);
    if (!(o.instability_warn_sigmas > 0) || !(o.instability_error_sigmas >= o.instability_warn_sigmas))
      r.fail("diagnostics.instability_warn_sigmas",
             "instability_warn_sigmas must be positive, and instability_error_sigmas not below it");
  }
  if (const YAML::Node o = root["output"]) r.path(o, "output", "trajectory", c.trajectory_out);
  if (c.planar_2d && c.initial_pose_search)
    r.fail("initial_pose", "search is the 3-D map's global search; with ndt.mode: 2d give the pose (or gnss)");
}

}  // namespace detail

namespace {

DaemonFusionConfig daemon_fusion_of(const RosParameters& p, const std::string& name) {
  DaemonFusionConfig f;
  f.name = name;
  f.config = read_fusion_config(p);
  f.odometry_topic = p.text("odometry_topic", f.odometry_topic);
  f.acceleration_topic = p.text("acceleration_topic", f.acceleration_topic);
  f.trajectory = p.path("trajectory");
  auto& unknown = f.config.unknown_keys;
  std::erase_if(unknown, [](const std::string& k) { return k == "odometry_topic" || k == "acceleration_topic" || k == "trajectory"; });
  return f;
}

}  // namespace

std::vector<DaemonFusionConfig> read_fusion_parameter_file(const std::string& file) {
  std::vector<DaemonFusionConfig> out;
  for (const std::string& node : filter_nodes(file)) out.push_back(daemon_fusion_of(RosParameters(file, node), node));
  if (out.empty()) throw std::runtime_error(file + ": no section configures a filter (odom0, imu0, ... or filter_type)");
  return out;
}

RunConfig read_run_config(const std::string& file, bool need_source) {
  Reader r{file, std::filesystem::path(file).parent_path()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  if (!root.IsMap()) r.fail("top level", "a configuration is a mapping (map, source, frames, ...)");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    static const char* known[] = {"map", "source", "frames", "initial_pose", "ground_truth", "odometry", "imu",
                                  "filter", "ndt", "localizer", "realtime", "output", "dds", "fusion", "gnss",
                                  "global_search", "viewer", "diagnostics"};
    if (std::find(std::begin(known), std::end(known), key) == std::end(known)) r.fail(key, "unknown section");
  }
  RunConfig c;
  c.file = file;
  detail::read_session_sections(root, r, c);
  const YAML::Node map = root["map"];
  c.scale_given = (map && (map["resolution"] || map["resolutions"])) || (root["filter"] && root["filter"]["leaf"]);
  if (!map && need_source) r.fail("map", "missing (map: {pcd: FILE, resolution: 1.0})");
  if (map) {
    r.only(map, "map", {"pcd", "path", "resolution", "resolutions", "display_leaf", "tiles", "max_memory_mb", "cell",
                        "cells", "overlapping", "z_min", "z_max"});
    r.path(map, "map", "pcd", c.map_pcd);
    r.path(map, "map", "path", c.map_pcd);
    r.get(map, "map", "display_leaf", c.map_display_leaf);
    if (const YAML::Node t = map["tiles"]) {
      TileLoadOptions& o = c.map_tiles.emplace();
      r.only(t, "map.tiles", {"radius_m", "update_distance_m", "prefetch_s"});
      r.get(t, "map.tiles", "radius_m", o.radius_m);
      r.get(t, "map.tiles", "update_distance_m", o.update_distance_m);
      r.get(t, "map.tiles", "prefetch_s", o.prefetch_s);
      if (!(o.radius_m > 0)) r.fail("map.tiles.radius_m", "must be positive");
      if (!(o.update_distance_m > 0)) r.fail("map.tiles.update_distance_m", "must be positive");
      if (!(o.prefetch_s >= 0)) r.fail("map.tiles.prefetch_s", "must not be negative");
    }
    std::size_t budget = 0;
    r.get(map, "map", "max_memory_mb", budget);
    if (budget > 0) {
      if (!c.map_tiles) r.fail("map.max_memory_mb", "bounds the tiles held: needs map.tiles (and a compiled map)");
      c.map_tiles->max_memory_mb = budget;
    }
  }
  if (c.map_pcd.empty() && need_source) r.fail("map.pcd", "missing (map.pcd or map.path: a PCD, a tile directory or a MAP.ndt)");
  if (c.initial_pose_from_gnss && c.gnss_datum.empty() && !c.map_pcd.empty()) c.gnss_datum = map_datum_path(c.map_pcd);

  // An absent section reads as an empty map: every key keeps its default.
  const YAML::Node s = root["source"] ? root["source"] : YAML::Node(YAML::NodeType::Map);
  if (!root["source"] && need_source) r.fail("source", "missing (source: {type: pcap, pcap: FILE})");
  r.get(s, "source", "type", c.source);
  if (c.source != "pcap" && c.source != "udp" && c.source != "topic" && c.source != "scans" && c.source != "bag")
    r.fail("source.type", "pcap, udp, topic, scans or bag");
  r.path(s, "source", "pcap", c.pcap);
  if (c.source == "pcap" && c.pcap.empty() && need_source) r.fail("source.pcap", "missing");
  r.path(s, "source", "scans", c.scans);
  r.path(s, "source", "times", c.scan_times);
  if (c.source == "scans" && c.scans.empty()) r.fail("source.scans", "missing (a folder of .pcd or KITTI .bin scans)");
  r.path(s, "source", "bag", c.bag);
  r.get(s, "source", "cloud_topic", c.bag_topic);
  if (c.source == "bag" && c.bag.empty()) r.fail("source.bag", "missing (a .bag, .db3, .mcap or rosbag2 directory)");
  if (c.source == "bag" && c.bag_topic.empty()) r.fail("source.cloud_topic", "missing (the PointCloud2, VelodyneScan, Ouster packet or LaserScan topic)");
  // Odometry and a gyro from a recording: the source's own unless named.
  if (c.odometry_bag.empty()) c.odometry_bag = c.bag;
  if (c.imu_bag.empty()) c.imu_bag = c.bag;
  if (c.gnss_bag.empty()) c.gnss_bag = c.bag;
  if (!c.gnss_bag_topic.empty() && c.gnss_bag.empty()) r.fail("gnss.bag", "missing (no source.bag to take it from)");
  if (!c.odometry_bag_topic.empty() && c.odometry_bag.empty()) r.fail("odometry.bag", "missing (no source.bag to take it from)");
  if (!c.imu_bag_topic.empty() && c.imu_bag.empty()) r.fail("imu.bag", "missing (no source.bag to take it from)");
  r.get(s, "source", "speed", c.speed);
  if (c.speed < 0) r.fail("source.speed", "must not be negative");
  r.get(s, "source", "loop", c.loop);
  if (c.loop && c.source != "pcap") r.fail("source.loop", "is for a pcap replay (bag play --loop replays a recording over DDS)");
  int port = 0;
  r.get(s, "source", "port", port);
  if (port < 0 || port > 65535) r.fail("source.port", "not a UDP port");
  c.port = static_cast<std::uint16_t>(port);
  r.get(s, "source", "topic", c.lidar_topic);
  r.get(s, "source", "reliable", c.reliable);
  r.get(s, "source", "sensor", c.decoder.sensor);
  r.path(s, "source", "calibration", c.decoder.calibration);
  r.path(s, "source", "metadata", c.decoder.metadata);
  r.get(s, "source", "cut_azimuth", c.decoder.cut_azimuth);

  if (const YAML::Node f = root["frames"]) {
    if (f["base_to_sensor"]) {
      const auto v = r.numbers(f, "frames", "base_to_sensor", 6);
      c.base_from_sensor = pose_from_vector(pose_vector_from_degrees(v));
    }
    r.path(f, "frames", "extrinsics", c.extrinsics_file);
    r.path(f, "frames", "urdf", c.urdf_file);
    std::string from;
    r.get(f, "frames", "extrinsics_from", from);
    if (!from.empty() && from != "config" && from != "tf") r.fail("frames.extrinsics_from", "config or tf");
    c.extrinsics_from_tf = from == "tf";
    const int sources = int{f["base_to_sensor"].IsDefined()} + int{!c.extrinsics_file.empty()} + int{!c.urdf_file.empty()} +
                        int{c.extrinsics_from_tf};
    if (sources > 1) r.fail("frames", "give one of base_to_sensor, extrinsics, urdf or extrinsics_from: tf");
  }

  if (const YAML::Node f = root["filter"]) {
    if (f["leaf"]) {
      const YAML::Node leaf = f["leaf"];
      if (leaf.IsScalar()) {
        double l = 0;
        r.get(f, "filter", "leaf", l);
        c.filter.leaf = Eigen::Vector3d::Constant(l);
      } else {
        const auto v = r.numbers(f, "filter", "leaf", 3);
        c.filter.leaf = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      // 0: no downsampling (a planar scan's thousand readings are matched as they are).
      if (!((c.filter.leaf.array() > 0).all() || (c.filter.leaf.array() == 0).all()))
        r.fail("filter.leaf", "must be positive (or 0: no downsampling)");
    }
    r.get(f, "filter", "min_range", c.filter.min_range);
    r.get(f, "filter", "max_range", c.filter.max_range);
    r.get(f, "filter", "deskew", c.deskew);
  } else {
    c.filter.leaf = Eigen::Vector3d::Constant(1.0);
  }
  c.filter.intensity = false;
  if (const YAML::Node o = root["output"]) {
    r.path(o, "output", "report_json", c.report_json);
    r.get(o, "output", "print_scans", c.print_scans);
  }
  if (const YAML::Node d = root["dds"]) {
    r.get(d, "dds", "enabled", c.dds);
    r.get(d, "dds", "node_name", c.node_name);
  }
  if (const YAML::Node v = root["viewer"]) {
    r.only(v, "viewer", {"enabled", "listen", "map_leaf", "score_resolution"});
    c.viewer = true;
    r.get(v, "viewer", "enabled", c.viewer);
    r.get(v, "viewer", "listen", c.viewer_listen);
    r.get(v, "viewer", "map_leaf", c.viewer_map_leaf);
    r.get(v, "viewer", "score_resolution", c.viewer_score_resolution);
    if (c.viewer && !c.dds) r.fail("viewer", "the viewer reads the daemon's topics: it needs dds.enabled");
  }
  if (const YAML::Node o = root["odometry"]) {
    r.get(o, "odometry", "speed_stddev", c.csv_stddev.speed);
    r.get(o, "odometry", "yaw_rate_stddev", c.csv_stddev.yaw_rate);
  }
  if (const YAML::Node i = root["imu"]) {
    r.get(i, "imu", "gyro_stddev", c.csv_stddev.gyro);
    r.get(i, "imu", "accel_stddev", c.csv_stddev.accel);
  }
  if (const YAML::Node f = root["fusion"]) {
    if (!f.IsMap()) r.fail("fusion", "a mapping of filters (ekf_local: {...}) or params_file: FILE");
    for (const auto& kv : f) {
      const std::string name = kv.first.as<std::string>();
      if (name == "params_file") {
        std::string params;
        r.path(f, "fusion", "params_file", params);
        for (auto& instance : read_fusion_parameter_file(params)) c.fusion.push_back(std::move(instance));
      } else {
        c.fusion.push_back(daemon_fusion_of(RosParameters::section(file, {"fusion", name}), name));
      }
    }
  }
  for (std::size_t i = 0; i < c.fusion.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.fusion[i].odometry_topic == c.fusion[j].odometry_topic)
        r.fail("fusion." + c.fusion[i].name, "publishes on " + c.fusion[i].odometry_topic + " as " + c.fusion[j].name +
                                                 " does: give one of them odometry_topic");
  if ((c.extrinsics_from_tf || c.needs_tf()) && !c.dds)
    r.fail("dds.enabled", "false, but the frames or the odometry come from /tf");
  if (!c.imu_topic.empty() && !c.dds) r.fail("dds.enabled", "false, but imu.topic is a DDS topic");
  if (!c.gnss_topic.empty() && !c.dds) r.fail("dds.enabled", "false, but gnss.topic is a DDS topic");
  return c;
}

SessionOptions read_session_options(const RosParameters& parameters) {
  const RosParameters::Impl& p = *parameters.impl_;
  const Reader r{p.file + ": " + p.node, std::filesystem::path(p.file).parent_path()};
  SessionOptions o;
  detail::read_session_sections(p.params, r, o);
  return o;
}

}  // namespace ndtloc::runtime
