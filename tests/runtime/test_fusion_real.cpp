// robot_localization's own acceptance test on its real Husky bag, with its own parameter files:
// `ndtloc fuse`'s engine must end within the tolerance of the reference final position.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/runtime/navsat_transform.hpp"
#include "ndtloc/runtime/recorded_fusion.hpp"
#include "test_support.hpp"

namespace ndtloc::runtime {
namespace {

// The static transform robot_localization's test launch publishes.
inline constexpr const char* kImuMount = "0 -0.3 0.52 -1.5707963267948966 0 1.5707963267948966 base_link imu_link";

struct Reference {
  const char* params;
  Eigen::Vector3d final;
  double tolerance;
};

RecordedFusionReport fuse(const std::filesystem::path& dir, const char* params) {
  const std::string file = (dir / params).string();
  RecordedFusionOptions o;
  o.bag = (dir / "robot_localization_test1.bag").string();
  o.config = read_fusion_config(RosParameters(file, first_filter_node(file)));
  o.static_transforms.push_back(parse_static_transform(kImuMount));
  return fuse_recording(o);
}

TEST(FusionRealData, HuskyBagEndsWhereRobotLocalizationsTestRequires) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto dir = data / "bags/ros1";
  for (const Reference& ref : {Reference{"robot_localization_test1_ekf.yaml", {-40.0454, -76.9988, -2.6974}, 1.0452},
                               Reference{"robot_localization_test1_ukf.yaml", {-39.7333, -76.9820, -2.4427}, 1.2910}}) {
    SCOPED_TRACE(ref.params);
    const RecordedFusionReport r = fuse(dir, ref.params);
    ASSERT_TRUE(r.final);
    const Eigen::Vector3d p = r.final->state.x.head<3>();
    const double distance = (p - ref.final).norm();
    std::printf("%s: final (%.4f, %.4f, %.4f), %.3f m from the reference (tolerance %.4f)\n", ref.params, p.x(), p.y(),
                p.z(), distance, ref.tolerance);
    EXPECT_LT(distance, ref.tolerance);
    EXPECT_LT(distance, 0.35);  // what we reach (0.235 m EKF, 0.150 m UKF), with a margin
    // Every message was read and every one of its measurements was accounted for.
    ASSERT_EQ(r.inputs.size(), 2u);
    EXPECT_EQ(r.inputs[0].messages, 3952u);
    EXPECT_EQ(r.inputs[1].messages, 11865u);
    EXPECT_EQ(r.inputs[0].counters.used, 3952u);
    // Each IMU message gives orientation, rates and acceleration; the few stamped before what was
    // already fused are counted as too old (smooth_lagged_data is off in these files).
    const auto& imu = r.inputs[1].counters;
    EXPECT_EQ(imu.used + imu.too_old, 3 * 11865u);
    EXPECT_LT(imu.too_old, 3 * 11865u / 20);
    EXPECT_EQ(r.inputs[1].refusals.total(), 0u);
  }
}

TEST(FusionRealData, LateImuMeasurementsAreFusedWhenSmoothing) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto dir = data / "bags/ros1";
  const std::string file = (dir / "robot_localization_test1_ekf.yaml").string();
  RecordedFusionOptions o;
  o.bag = (dir / "robot_localization_test1.bag").string();
  o.config = read_fusion_config(RosParameters(file, first_filter_node(file)));
  o.config.estimator.smooth_lagged_data = true;
  o.config.estimator.history_length_s = 1.0;
  o.static_transforms.push_back(parse_static_transform(kImuMount));
  const RecordedFusionReport r = fuse_recording(o);
  ASSERT_TRUE(r.final);
  const auto& imu = r.inputs[1].counters;
  EXPECT_EQ(imu.used, 3 * 11865u);
  EXPECT_GT(imu.late, 0u);
  EXPECT_EQ(imu.too_old, 0u);
  EXPECT_LT((r.final->state.x.head<3>() - Eigen::Vector3d(-40.0454, -76.9988, -2.6974)).norm(), 1.0452);
}

TEST(FusionConfig, RobotLocalizationsFilesReadWithTheirInputs) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const std::string file = (data / "bags/ros1/robot_localization_test1_ukf.yaml").string();
  EXPECT_EQ(first_filter_node(file), "test_ukf_localization_node_bag1_ukf");
  const FusionConfig c = read_fusion_config(RosParameters(file, first_filter_node(file)));
  EXPECT_EQ(c.estimator.type, fusion::FilterType::Ukf);
  EXPECT_DOUBLE_EQ(c.estimator.ukf.alpha, 0.001);
  EXPECT_DOUBLE_EQ(c.frequency, 30.0);
  EXPECT_EQ(c.world_frame, "odom");
  ASSERT_EQ(c.inputs.size(), 2u);
  EXPECT_EQ(c.inputs[0].name, "odom0");
  EXPECT_EQ(c.inputs[0].topic, "/husky_velocity_controller/odom");
  EXPECT_TRUE(c.inputs[0].config.mask[fusion::kVx] && !c.inputs[0].config.mask[fusion::kX]);
  EXPECT_EQ(c.inputs[1].name, "imu0");
  EXPECT_TRUE(c.inputs[1].config.remove_gravitational_acceleration);
  EXPECT_FALSE(c.inputs[1].config.mask[fusion::kVyaw]);
  EXPECT_DOUBLE_EQ(c.estimator.process_noise(fusion::kAz, fusion::kAz), 0.015);
  EXPECT_TRUE(std::isinf(c.inputs[1].config.pose_rejection_sigmas));
  EXPECT_TRUE(c.unknown_keys.empty());
}

}  // namespace
}  // namespace ndtloc::runtime

namespace ndtloc::runtime {
namespace {

// navsat_transform on the Husky bag: its own fixes, its IMU's heading and the EKF's odometry, the
// horizontal distance of each fix (in the odom frame) to the filter's track at that time.
struct NavSatRun {
  std::vector<double> errors;  // sorted
  std::vector<double> first_errors;  // of the first 100 fixes after the transform, in order
  NavSatCounters counters;
  std::optional<io::msg::NavSatFix> filtered;
  double track_rms = 0;
  double median() const { return errors[errors.size() / 2]; }
  double p95() const { return errors[errors.size() * 95 / 100]; }
};

NavSatRun run_navsat(const std::filesystem::path& dir, const NavSatOptions& options) {
  const std::string file = (dir / "robot_localization_test1_ekf.yaml").string();
  RecordedFusionOptions o;
  o.bag = (dir / "robot_localization_test1.bag").string();
  o.config = read_fusion_config(RosParameters(file, first_filter_node(file)));
  const StaticTransform mount = parse_static_transform(kImuMount);
  o.static_transforms.push_back(mount);
  std::vector<FusionOutput> track;
  o.on_output = [&](const FusionOutput& f) { track.push_back(f); };
  fuse_recording(o);

  NavSatTransform navsat(options);
  const auto bag = io::open_bag(o.bag);
  bag->set_topic_filter({"/imu/data", "/fix"});
  std::size_t next = 0;
  NavSatRun run;
  io::BagMessage m;
  while (bag->next(m)) {
    const io::BagTopic& t = bag->summary().topics[m.topic];
    const double stamp = from_ns(m.log_time_ns);
    for (; next < track.size() && track[next].state.stamp <= stamp; ++next) {
      io::msg::Odometry odom;
      odom.header.stamp_ns = to_ns(track[next].state.stamp);
      odom.pose.position = track[next].state.x.head<3>();
      odom.pose.orientation = Eigen::Quaterniond(track[next].world_from_base().rotation());
      navsat.add_odometry(odom);
    }
    if (t.name == "/imu/data") {
      navsat.add_imu(io::msg::decode_as<io::msg::Imu>(m.data, t.encoding), mount.parent_from_child);
      continue;
    }
    const auto fix = navsat.add_fix(io::msg::decode_as<io::msg::NavSatFix>(m.data, t.encoding), Eigen::Isometry3d::Identity());
    if (fix && next > 0) run.errors.push_back((fix->pose.position - track[next - 1].state.x.head<3>()).head<2>().norm());
  }
  run.first_errors.assign(run.errors.begin(), run.errors.begin() + std::min<std::size_t>(100, run.errors.size()));
  std::sort(run.first_errors.begin(), run.first_errors.end());
  std::sort(run.errors.begin(), run.errors.end());
  run.counters = navsat.counters();
  run.filtered = navsat.filtered_fix();
  run.track_rms = navsat.track_alignment_rms();
  return run;
}

TEST(NavSatRealData, HuskyFixesLieAlongTheFilteredTrackWhenTheHeadingComesFromTheTrack) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto dir = data / "bags/ros1";
  // The IMU's heading, as robot_localization takes it: this IMU's yaw is not ENU (north-referenced
  // and magnetic), so without the right yaw_offset and declination the fixes land rotated.
  const NavSatRun imu = run_navsat(dir, NavSatOptions{});
  NavSatOptions by_track;
  by_track.align_by_track = true;
  const NavSatRun track = run_navsat(dir, by_track);

  for (const auto* r : {&imu, &track})
    std::printf("%s: fixes used %llu (before the transform %llu); distance to the EKF's track: median %.2f m, p95 %.2f m, max %.2f m\n",
                r == &imu ? "IMU heading" : "track heading", static_cast<unsigned long long>(r->counters.used),
                static_cast<unsigned long long>(r->counters.before_transform), r->median(), r->p95(), r->errors.back());
  EXPECT_EQ(imu.counters.used + imu.counters.no_fix + imu.counters.before_transform, 989u);
  EXPECT_EQ(track.counters.used + track.counters.no_fix + track.counters.before_transform, 989u);
  EXPECT_GT(imu.median(), 50.0);  // what a wrong compass does
  // Fitted once the fixes span 15 m (77 fixes, ~30 s) and refined by every fix after: the next 100
  // fixes (40 s) lie on the track (median 2.6 m). The odom frame drifts away from GNSS over the 395 s
  // loop (wheel odometry and a magnetic yaw; the fit's rms over all of it is 21 m), which a
  // map-frame instance with /odometry/gps as an input corrects: median 5.9 m, p95 39 m overall.
  EXPECT_GT(track.counters.used, 900u);
  EXPECT_LT(track.median(), 10.0);
  ASSERT_FALSE(track.first_errors.empty());
  EXPECT_LT(track.first_errors[track.first_errors.size() / 2], 3.5);
  std::printf("track heading: the first 100 fixes after the fit: median %.2f m, max %.2f m; fit rms %.2f m\n",
              track.first_errors[track.first_errors.size() / 2], track.first_errors.back(), track.track_rms);
  // The filtered track back out as a fix is where the vehicle was.
  ASSERT_TRUE(track.filtered);
  EXPECT_NEAR(track.filtered->latitude, 42.3758, 0.01);
  EXPECT_NEAR(track.filtered->longitude, -71.1474, 0.01);
}

TEST(NavSat, UtmAndLocalEnuRoundTripAndTheDatumIsTheOrigin) {
  for (bool local : {false, true}) {
    SCOPED_TRACE(local ? "local ENU" : "UTM");
    NavSatOptions opt;
    opt.use_local_cartesian = local;
    opt.datum = std::array<double, 3>{42.3758120, -71.1473947, 0.0};
    NavSatTransform n(opt);
    io::msg::NavSatFix f;
    f.header.stamp_ns = 1'000'000'000;
    f.latitude = 42.3758120, f.longitude = -71.1473947, f.altitude = 0;
    f.position_covariance = {1, 0, 0, 0, 1, 0, 0, 0, 4};
    auto at = n.add_fix(f, Eigen::Isometry3d::Identity());
    ASSERT_TRUE(at);
    EXPECT_LT(at->pose.position.norm(), 1e-6);
    // 0.001 degree north is 111.0 m north, east of it 82.2 m at this latitude: the world's x is east.
    f.latitude += 0.001;
    at = n.add_fix(f, Eigen::Isometry3d::Identity());
    EXPECT_NEAR(at->pose.position.y(), 111.05, 0.5);
    EXPECT_NEAR(at->pose.position.x(), 0.0, local ? 1e-6 : 3.5);  // UTM grid north is 1.45 degrees off true north here
    io::msg::Odometry odom;
    odom.header.stamp_ns = 2'000'000'000;
    odom.pose.position = at->pose.position;
    n.add_odometry(odom);
    const auto back = n.filtered_fix();
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->latitude, f.latitude, 1e-9);
    EXPECT_NEAR(back->longitude, f.longitude, 1e-9);
    f.status = -1;
    EXPECT_FALSE(n.add_fix(f, Eigen::Isometry3d::Identity()));
    f.status = 0;
    f.latitude = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(n.add_fix(f, Eigen::Isometry3d::Identity()));
    EXPECT_EQ(n.counters().no_fix, 1u);
    EXPECT_EQ(n.counters().not_finite, 1u);
  }
}

}  // namespace
}  // namespace ndtloc::runtime
