// robot_localization's own acceptance test on its real Husky bag, with its own parameter files:
// `ndtloc fuse`'s engine must end within the tolerance of the reference final position.
#include <gtest/gtest.h>

#include "ndtloc/runtime/recorded_fusion.hpp"
#include "test_support.hpp"

namespace ndtloc::runtime {
namespace {

// The static transform robot_localization's test launch publishes.
constexpr const char* kImuMount = "0 -0.3 0.52 -1.5707963267948966 0 1.5707963267948966 base_link imu_link";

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
