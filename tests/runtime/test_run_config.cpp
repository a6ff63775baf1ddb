// The daemon's configuration: the demo file reads, relative paths resolve against the file, and a
// wrong entry is named with its file and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/runtime/ros_parameters.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/runtime/static_transform.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

TEST(RunConfig, TheDemoConfigurationReads) {
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  const auto c = runtime::read_run_config(demo + "config.yaml");
  EXPECT_EQ(c.source, "pcap");
  EXPECT_EQ(c.speed, 1.0);
  EXPECT_EQ(c.map.resolution, 1.0);
  EXPECT_EQ(c.pcap, std::filesystem::path(demo + "../../build/demo/drive/packets.pcap").lexically_normal().string());
  EXPECT_TRUE(c.initial_pose_search);
  EXPECT_EQ(c.pyramid(), (std::vector<double>{4, 2, 1}));
  EXPECT_EQ(c.global.search.budget_ms, 1500);
  EXPECT_EQ(c.global.after_lost_s, 10);
  EXPECT_FALSE(c.odometry_csv.empty());
  EXPECT_EQ(c.filter.leaf, Eigen::Vector3d::Constant(1.0));
  EXPECT_EQ(c.filter.max_range, 80.0);
  EXPECT_EQ(c.localizer.min_fit, 0.4);
  EXPECT_EQ(c.localizer.max_weak_share, 0.25);
  EXPECT_EQ(c.localizer.max_sigma, 0);  // no absolute limit by default
  EXPECT_EQ(c.localizer.covariance, CovarianceMode::Resample);
  EXPECT_EQ(c.localizer.motion.odometry_drift, 0.02);
  EXPECT_FALSE(c.imu_csv.empty());
  EXPECT_EQ(c.diagnostics.ellipse_long.warn, 1.2);
  EXPECT_EQ(c.diagnostics.ellipse_lateral.error, 0.3);
  EXPECT_EQ(c.diagnostics.instability.window, 1.0);
  EXPECT_EQ(c.diagnostics.instability_error_sigmas, 5);
  // Its robot_localization pair: an odom and a map instance, every key known.
  const auto filters = runtime::read_fusion_parameter_file(demo + "fusion.param.yaml");
  ASSERT_EQ(filters.size(), 2u);
  EXPECT_FALSE(filters[0].config.is_map_instance());
  EXPECT_TRUE(filters[1].config.is_map_instance());
  for (const auto& f : filters) EXPECT_TRUE(f.config.unknown_keys.empty()) << f.name;
}

// ROS 2 reads nested mappings under ros__parameters as dotted names: both spellings are one parameter.
TEST(RunConfig, DottedParameterNamesReachNestedMappings) {
  testing::TempDir dir;
  std::ofstream(dir.file("p.yaml")) << "n:\n  ros__parameters:\n    dynamic_map: {radius_m: 80.0, deep: {on: true}}\n"
                                    << "    flat.name: 3.0\n";
  const runtime::RosParameters p(dir.file("p.yaml"), "n");
  EXPECT_EQ(p.number("dynamic_map.radius_m", 150), 80.0);
  EXPECT_TRUE(p.flag("dynamic_map.deep.on", false));
  EXPECT_EQ(p.number("flat.name", 0), 3.0);
  EXPECT_EQ(p.number("dynamic_map.missing", 7), 7.0);
  EXPECT_EQ(p.number("dynamic_map.radius_m.below", 7), 7.0);  // not a mapping
  EXPECT_EQ(p.number("nothing.at.all", 9), 9.0);
  EXPECT_THROW(p.flag("dynamic_map.radius_m", false), std::runtime_error);  // wrong type, named
  EXPECT_EQ(p.number("dynamic_map.radius_m", 150), 80.0);  // looking did not change the file's values
}

// `localize` derives the NDT's scale from the data unless the configuration gives it (either key).
TEST(RunConfig, AScaleIsGivenByTheMapsResolutionOrTheFiltersLeaf) {
  testing::TempDir dir;
  const auto given = [&](const std::string& text) {
    std::ofstream(dir.file("c.yaml")) << text;
    return runtime::read_run_config(dir.file("c.yaml"), /*need_source=*/false).scale_given;
  };
  EXPECT_FALSE(given("localizer: {min_fit: 0.5}\n"));
  EXPECT_FALSE(given("map: {pcd: m.pcd}\nfilter: {deskew: false}\n"));
  EXPECT_TRUE(given("map: {resolution: 0.5}\n"));
  EXPECT_TRUE(given("map: {resolution: 0.5, resolutions: [2, 1]}\n"));
  EXPECT_TRUE(given("filter: {leaf: 0.3}\n"));
}

// The node's ROS parameters and the daemon's file are one schema: the same sections under
// ros__parameters give the same session options, defaults included; errors name file, node and key.
TEST(RunConfig, NodeParametersAndTheDaemonsFileGiveTheSameSession) {
  testing::TempDir dir;
  const std::string sections =
      "frames: {map: world, base_link: base, publish_tf: map_to_odom}\n"
      "ground_truth: gt.tum\ninitial_pose: ground_truth\nodometry: {topic: /wheels, wait_ms: 20}\n"
      "imu: {topic: /imu, frame: imu_link}\nndt: {step_size: 0.2, max_iterations: 12, threads: 1, simd: baseline}\n"
      "localizer: {min_nvtl: 1.5, max_jump: 0.5}\nrealtime: {queue: 4, deadline_ms: 80}\noutput: {trajectory: out.tum}\n";
  // map.pcd and source are the daemon's own keys.
  std::ofstream(dir.file("daemon.yaml")) << "map: {pcd: m.pcd, resolution: 2.0}\nsource: {pcap: p.pcap}\n" << sections;
  {
    std::ofstream f(dir.file("nodes.param.yaml"));
    f << "ndt_scanmatcher:\n  ros__parameters:\n    map: {resolution: 2.0}\n";
    std::istringstream lines(sections);
    for (std::string line; std::getline(lines, line);) f << "    " << line << "\n";
  }
  const runtime::SessionOptions d = runtime::read_run_config(dir.file("daemon.yaml"));
  const runtime::SessionOptions n = runtime::read_session_options(runtime::RosParameters(dir.file("nodes.param.yaml"), "ndt_scanmatcher"));
  for (const auto* o : {&d, &n}) {
    EXPECT_EQ(o->map.resolution, 2.0);
    EXPECT_EQ(o->map_frame, "world");
    EXPECT_EQ(o->base_frame, "base");
    EXPECT_EQ(o->odom_frame, "odom");  // a default
    EXPECT_TRUE(o->publish_map_to_odom);
    EXPECT_EQ(o->ground_truth, dir.file("gt.tum"));  // relative to the file
    EXPECT_TRUE(o->initial_pose_from_ground_truth);
    EXPECT_EQ(o->odometry_topic, "/wheels");
    EXPECT_EQ(o->odometry_wait_ms, 20);
    EXPECT_EQ(o->imu_topic, "/imu");
    EXPECT_EQ(o->imu_frame, "imu_link");
    EXPECT_EQ(o->localizer.ndt.step_size, 0.2);
    EXPECT_EQ(o->localizer.ndt.max_iterations, 12);
    EXPECT_EQ(o->localizer.ndt.trans_epsilon, NdtOptions{}.trans_epsilon);
    EXPECT_EQ(o->localizer.ndt.max_correction, runtime::kMaxCorrection);
    EXPECT_EQ(o->threads, 1);
    EXPECT_EQ(o->localizer.ndt.simd, Simd::Baseline);
    EXPECT_EQ(o->localizer.min_nvtl, 1.5);
    EXPECT_EQ(o->localizer.max_jump, 0.5);
    EXPECT_EQ(o->localizer.max_jump_deg, LocalizerOptions{}.max_jump_deg);
    EXPECT_EQ(o->queue, 4u);
    EXPECT_EQ(o->deadline_ms, 80);
    EXPECT_EQ(o->trajectory_out, dir.file("out.tum"));
  }
  std::ofstream(dir.file("bad.param.yaml")) << "ndt_scanmatcher:\n  ros__parameters:\n    ndt: {step_size: large}\n";
  try {
    runtime::read_session_options(runtime::RosParameters(dir.file("bad.param.yaml"), "ndt_scanmatcher"));
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.param.yaml: ndt_scanmatcher: ndt.step_size: 'large' is not a valid value"),
              std::string::npos)
        << e.what();
  }
}

TEST(RunConfig, ErrorsNameTheFileAndTheKey) {
  testing::TempDir dir;
  struct Case {
    const char* yaml;
    const char* error;
  };
  const std::string base = "map: {pcd: m.pcd}\nsource: {type: pcap, pcap: p.pcap}\n";
  for (const Case& c : {Case{"source: {type: pcap, pcap: p.pcap}\n", "map: missing"},
                        Case{"map: {pcd: m.pcd}\nsource: {type: serial}\n", "source.type: pcap, udp, topic, scans or bag"},
                        Case{"map: {pcd: m.pcd}\nsource: {type: scans}\n", "source.scans: missing"},
                        Case{"map: {pcd: m.pcd}\nsource: {type: bag, bag: b.mcap}\n", "source.cloud_topic: missing"},
                        Case{"map: {pcd: m.pcd, resolution: -1}\nsource: {pcap: p.pcap}\n", "map.resolution: must be positive"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap, speed: fast}\n", "source.speed: 'fast' is not a valid value"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nfilter: {leaf: [1, 2]}\n", "filter.leaf: needs 3 numbers"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ninitial_pose: [1, 2]\n", "initial_pose: is [x, y, z"},
                        Case{"map: {pcd: m.pcd, resolutions: [4, 0.5]}\nsource: {pcap: p.pcap}\n",
                             "map.resolutions: every level is at least map.resolution"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nglobal_search: {cell: 0}\n",
                             "global_search.cell: must be positive"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nglobal_search: {budget: 3}\n",
                             "global_search.budget: unknown key"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nodometry: {}\n", "odometry: give one of csv, topic, bag_topic or tf: true"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nframes: {extrinsics: e.yaml, urdf: r.urdf}\n",
                             "frames: give one of base_to_sensor, extrinsics, urdf or extrinsics_from: tf"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nframes: {publish_tf: odom}\n",
                             "frames.publish_tf: map_to_base_link, map_to_odom or none"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ninitial_pose: gnss\n", "initial_pose: 'gnss' needs a gnss section"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ngnss: {datum: d.yaml}\n", "gnss: give one of csv, topic or bag_topic"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nfusion: [ekf]\n", "fusion: a mapping of filters"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nfusion: {a: {odom0: /odom}, b: {imu0: /imu}}\n",
                             "fusion.b: publishes on /odometry/filtered as a does"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nframes: {extrinsics_from: tf}\ndds: {enabled: false}\n",
                             "dds.enabled: false, but the frames or the odometry come from /tf"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nmapp: {}\n", "mapp: unknown section"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nimu: {frame: imu_link}\n", "imu: give one of csv, topic or bag_topic"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nimu: {topic: /imu}\ndds: {enabled: false}\n",
                             "dds.enabled: false, but imu.topic is a DDS topic"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nrealtime: {queue: 0}\n", "realtime.queue: must hold"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nlocalizer: {max_weak_share: -1}\n",
                             "localizer.max_weak_share: must not be negative"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nlocalizer: {search_min_relative_sharpness: -1}\n",
                             "localizer.search_min_relative_sharpness: must not be negative"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nlocalizer: {search_min_relative_cover: -1}\n",
                             "localizer.search_min_relative_cover: must not be negative"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nlocalizer: {covariance: sandwich}\n",
                             "localizer.covariance: 'sandwich' is not one of resample, laplace, fixed, multi_ndt, multi_ndt_score"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nlocalizer: {covariance: multi_ndt_score, multi_ndt_temperature: 0}\n",
                             "localizer.multi_ndt_temperature: must be positive"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nlocalizer: {covariance: fixed, fixed_position_sigma: 0}\n",
                             "localizer.fixed_position_sigma: fixed_position_sigma and fixed_rotation_sigma must be positive"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nlocalizer: {odometry_drift: -0.01}\n",
                             "localizer.odometry_drift: odometry_drift (a share) and odometry_yaw_drift (rad/s) must not be negative"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ndiagnostics: {ellipse_warn: 2, ellipse_error: 1}\n",
                             "diagnostics.ellipse_warn: ellipse_warn must not be negative, and ellipse_error not below it"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ndiagnostics: {instability_window: 0}\n",
                             "diagnostics.instability_window: must be positive (seconds)"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ndiagnostics: {instability_warn_sigmas: 4, instability_error_sigmas: 3}\n",
                             "diagnostics.instability_warn_sigmas: instability_warn_sigmas must be positive, and instability_error_sigmas not below it"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ndiagnostics: {elipse_warn: 1}\n",
                             "diagnostics.elipse_warn: unknown key"},
                        Case{"map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\nndt: {simd: sse9}\n",
                             "ndt.simd: 'sse9' is not one of auto, baseline, avx2, avx512"}}) {
    std::ofstream(dir.file("bad.yaml")) << c.yaml;
    try {
      runtime::read_run_config(dir.file("bad.yaml"));
      ADD_FAILURE() << c.yaml;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(c.error), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    }
  }
  std::ofstream(dir.file("ok.yaml")) << base;
  EXPECT_EQ(runtime::read_run_config(dir.file("ok.yaml")).map_pcd, dir.file("m.pcd"));
  std::ofstream(dir.file("tf.yaml")) << base << "frames: {urdf: robot.urdf, publish_tf: map_to_odom, odom: odom_wheels}\n"
                                     << "odometry: {tf: true, wait_ms: 20}\nimu: {topic: /imu/data, frame: imu_link}\n";
  const auto tf = runtime::read_run_config(dir.file("tf.yaml"));
  EXPECT_EQ(tf.urdf_file, dir.file("robot.urdf"));
  EXPECT_TRUE(tf.publish_map_to_odom);
  EXPECT_TRUE(tf.odometry_from_tf);
  EXPECT_EQ(tf.odom_frame, "odom_wheels");
  EXPECT_EQ(tf.odometry_wait_ms, 20);
  EXPECT_EQ(tf.imu_topic, "/imu/data");
  EXPECT_EQ(tf.imu_frame, "imu_link");
}

// The fusion section: filters inline (robot_localization's keys without ros__parameters) or every
// filter section of a parameter file; our keys are not listed as unknown; the GNSS start's datum
// defaults to the map's.
TEST(RunConfig, FusionFiltersInlineOrFromAParameterFile) {
  testing::TempDir dir;
  std::ofstream(dir.file("rl.yaml")) << "ekf_local:\n  ros__parameters:\n    frequency: 40.0\n    odom0: /odom\n"
                                     << "    odom0_config: [false, false, false, false, false, false, true, false, false,"
                                        " false, false, true, false, false, false]\n    trajectory: local.tum\n"
                                     << "navsat_transform:\n  ros__parameters:\n    zero_altitude: true\n"
                                     << "ekf_global:\n  ros__parameters:\n    world_frame: map\n    pose0: /localized_pose\n"
                                     << "    odometry_topic: /odometry/global\n    wobble: 3\n";
  std::ofstream(dir.file("run.yaml")) << "map: {pcd: m.pcd}\nsource: {pcap: p.pcap}\ninitial_pose: gnss\n"
                                      << "gnss: {csv: gnss.csv, min_track: 8}\n"
                                      << "fusion:\n  params_file: rl.yaml\n"
                                      << "  ukf_extra: {filter_type: ukf, imu0: /imu, odometry_topic: /odometry/imu, trajectory: imu.tum}\n";
  const auto c = runtime::read_run_config(dir.file("run.yaml"));
  ASSERT_EQ(c.fusion.size(), 3u);  // the navsat section configures no filter
  EXPECT_EQ(c.fusion[0].name, "ekf_local");
  EXPECT_EQ(c.fusion[0].config.frequency, 40.0);
  EXPECT_EQ(c.fusion[0].trajectory, dir.file("local.tum"));
  EXPECT_TRUE(c.fusion[0].config.unknown_keys.empty());
  EXPECT_EQ(c.fusion[1].name, "ekf_global");
  EXPECT_TRUE(c.fusion[1].config.is_map_instance());
  EXPECT_EQ(c.fusion[1].odometry_topic, "/odometry/global");
  EXPECT_EQ(c.fusion[1].config.unknown_keys, std::vector<std::string>{"wobble"});
  EXPECT_EQ(c.fusion[2].name, "ukf_extra");
  EXPECT_EQ(c.fusion[2].config.estimator.type, fusion::FilterType::Ukf);
  EXPECT_EQ(c.fusion[2].trajectory, dir.file("imu.tum"));
  EXPECT_TRUE(c.initial_pose_from_gnss);
  EXPECT_EQ(c.gnss_csv, dir.file("gnss.csv"));
  EXPECT_EQ(c.gnss_datum, dir.file("m.datum.yaml"));
  EXPECT_EQ(c.gnss_start.min_track, 8.0);
  std::ofstream(dir.file("none.yaml")) << "navsat_transform:\n  ros__parameters:\n    zero_altitude: true\n";
  EXPECT_THROW(runtime::read_fusion_parameter_file(dir.file("none.yaml")), std::runtime_error);
}

// static_transform_publisher's two forms give the same transform; frames as tf2 names them.
// Found by fuzz_config: a sensor key of 121 digits (odom888...0) made stoi throw out_of_range, an
// exception that is not a refusal. Now refused naming the file, the node and the key.
TEST(RunConfig, ASensorNumberOfManyDigitsIsRefused) {
  testing::TempDir dir;
  std::ofstream(dir.file("f.yaml")) << "ekf:\n  ros__parameters:\n    frequency: 50.0\n    odom" << std::string(120, '8')
                                    << "0: /odom\n    odom0: /odom\n";
  const std::string why = testing::refusal([&] { (void)runtime::read_fusion_parameter_file(dir.file("f.yaml")); });
  EXPECT_NE(why.find("f.yaml: ekf: parameter 'odom8888"), std::string::npos) << why;
  EXPECT_NE(why.find("a sensor number of more than 4 digits"), std::string::npos) << why;
}

// ndt.mode: 2d - the planar map's settings, the 2-D thresholds by default, a search start refused.
TEST(RunConfig, TheTwoDimensionalModeReads) {
  testing::TempDir dir;
  std::ofstream(dir.file("c.yaml")) << "map: {path: m.yaml, cell: 0.25, cells: [2, 1], z_min: 0.1, z_max: 0.5}\n"
                                       "source: {type: bag, bag: s.mcap, cloud_topic: /scan}\nndt: {mode: 2d}\n"
                                       "filter: {leaf: 0}\n";
  const runtime::RunConfig c = runtime::read_run_config(dir.file("c.yaml"), true);
  EXPECT_TRUE(c.planar_2d);
  EXPECT_EQ(c.map_2d.cell, 0.25);
  EXPECT_TRUE(c.map_2d.overlapping);
  EXPECT_EQ(c.pyramid_2d(), (std::vector<double>{2, 1, 0.25}));
  EXPECT_EQ(c.map_z_min, 0.1);
  EXPECT_EQ(c.localizer.min_nvtl, kPlanarMinNvtl);
  EXPECT_EQ(c.localizer.max_sigma_ratio, kPlanarMaxSigmaRatio);
  EXPECT_EQ(c.filter.leaf, Eigen::Vector3d::Zero());
  const auto refused = [&](const std::string& yaml) {
    std::ofstream(dir.file("bad.yaml")) << yaml;
    return testing::refusal([&] { (void)runtime::read_run_config(dir.file("bad.yaml"), false); });
  };
  EXPECT_NE(refused("ndt: {mode: 2.5d}\n").find("ndt.mode"), std::string::npos);
  EXPECT_NE(refused("ndt: {mode: 2d}\ninitial_pose: search\n").find("with ndt.mode: 2d give the pose"), std::string::npos);
  EXPECT_NE(refused("map: {cell: 0.5, cells: [0.25]}\n").find("map.cells"), std::string::npos);
  EXPECT_NE(refused("map: {z_min: 1, z_max: 0}\n").find("map.z_max"), std::string::npos);
}

TEST(StaticTransform, BothFormsOfTheCommandLine) {
  const auto rpy = runtime::parse_static_transform("0 -0.3 0.52 -1.5707963267948966 0 1.5707963267948966 /base_link imu_link");
  const auto q = runtime::parse_static_transform("0 -0.3 0.52 -0.5 -0.5 0.5 0.5 base_link imu_link");
  EXPECT_EQ(rpy.parent, "base_link");
  EXPECT_EQ(rpy.child, "imu_link");
  EXPECT_TRUE(rpy.parent_from_child.isApprox(q.parent_from_child, 1e-12));
  for (const char* bad : {"1 2 x 0 0 0 1 a b", "1 2 3 0 0 0 a a", "1 2 3 0 0 0 0 a b", "1 2 3 a b"})
    EXPECT_THROW(runtime::parse_static_transform(bad), std::invalid_argument) << bad;
}

// The replayed odometry and IMU files as `ndtloc sim drive` writes them; a bad line is named.
TEST(RunConfig, OdometryAndImuFilesReadAndNameABadLine) {
  testing::TempDir dir;
  std::ofstream(dir.file("odom.csv")) << "t,speed,yaw_rate\n10.0,2.0,0.1\n10.1,2.0,0.1\n\n10.2,4.0,0.3\n";
  const auto odometry = io::read_odometry_csv(dir.file("odom.csv"));
  EXPECT_EQ(odometry.size(), 3u);
  const auto w = odometry.mean_twist(10.0, 10.1);
  ASSERT_TRUE(w);
  EXPECT_NEAR(w->linear.x(), 2.0, 1e-9);
  EXPECT_NEAR(w->angular.z(), 0.1, 1e-9);
  std::ofstream(dir.file("imu.csv")) << "t,wx,wy,wz,ax,ay,az\n10.0,0.01,0.02,0.5,0,0,9.8\n10.1,0.01,0.02,0.5,0,0,9.8\n";
  const auto gyro = io::read_imu_csv(dir.file("imu.csv")).mean_twist(10.0, 10.1);
  ASSERT_TRUE(gyro);
  EXPECT_TRUE(gyro->angular.isApprox(Eigen::Vector3d(0.01, 0.02, 0.5)));
  EXPECT_EQ(gyro->linear, Eigen::Vector3d::Zero());
  struct Case {
    const char* file;
    const char* text;
    const char* error;
    bool imu;
  };
  for (const Case& c : {Case{"o1.csv", "t,speed,yaw_rate\n1,2,3\n1;2;3\n", "o1.csv: line 3 is not t,speed,yaw_rate", false},
                        Case{"o2.csv", "t,speed,yaw_rate\n1,2\n", "o2.csv: line 2 is not t,speed,yaw_rate", false},
                        Case{"i1.csv", "t,wx,wy,wz,ax,ay,az\n1,2,3\n", "i1.csv: line 2 is not t,wx,wy,wz,ax,ay,az", true}}) {
    std::ofstream(dir.file(c.file)) << c.text;
    try {
      c.imu ? (void)io::read_imu_csv(dir.file(c.file)) : (void)io::read_odometry_csv(dir.file(c.file));
      ADD_FAILURE() << c.text;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), dir.file(c.error)) << c.text;
    }
  }
  EXPECT_THROW(io::read_imu_csv(dir.file("missing.csv")), std::runtime_error);
}

}  // namespace
}  // namespace ndtloc
