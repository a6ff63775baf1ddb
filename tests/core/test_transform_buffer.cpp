#include <gtest/gtest.h>

#include <cmath>

#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/transform_buffer.hpp"

namespace ndtloc {
namespace {

Eigen::Isometry3d pose(double x, double y, double z, double yaw_deg) {
  Vector6d v;
  v << x, y, z, 0, 0, yaw_deg * M_PI / 180;
  return pose_from_vector(v);
}

void expect_near(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol = 1e-12) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), tol) << a.matrix() << "\nvs\n" << b.matrix();
}

// A robot as REP-105 draws it: map -> odom -> base_link -> {velodyne, imu}.
TransformBuffer robot() {
  TransformBuffer tf;
  EXPECT_TRUE(tf.set("base_link", "velodyne", 0, pose(1.2, 0, 1.8, 2), true));
  EXPECT_TRUE(tf.set("base_link", "imu", 0, pose(0, 0.1, 0.3, 0), true));
  EXPECT_TRUE(tf.set("odom", "base_link", 10.0, pose(0, 0, 0, 0), false));
  EXPECT_TRUE(tf.set("odom", "base_link", 11.0, pose(2, 0, 0, 90), false));
  return tf;
}

TEST(TransformBuffer, ChainsStaticAndInterpolatedEdges) {
  const TransformBuffer tf = robot();
  const auto t = tf.lookup("odom", "velodyne", 10.5);
  ASSERT_TRUE(t);
  expect_near(*t, pose(1, 0, 0, 45) * pose(1.2, 0, 1.8, 2));
  // The other way round is the inverse; exactly at a stamp, no interpolation.
  expect_near(*tf.lookup("velodyne", "odom", 10.5), t->inverse());
  expect_near(*tf.lookup("odom", "base_link", 11.0), pose(2, 0, 0, 90));
  // Siblings through their parent; a frame to itself.
  expect_near(*tf.lookup("imu", "velodyne", 3.0), pose(0, 0.1, 0.3, 0).inverse() * pose(1.2, 0, 1.8, 2));
  expect_near(*tf.lookup("imu", "imu", 3.0), Eigen::Isometry3d::Identity());
}

TEST(TransformBuffer, TimeZeroIsTheNewestCommonTime) {
  TransformBuffer tf = robot();
  expect_near(*tf.lookup("odom", "velodyne", 0), pose(2, 0, 0, 90) * pose(1.2, 0, 1.8, 2));
  ASSERT_TRUE(tf.set("map", "odom", 10.2, pose(5, 5, 0, 0), false));
  // map <- odom is known only at 10.2: the chain's newest common time is 10.2.
  expect_near(*tf.lookup("map", "base_link", 0), pose(5, 5, 0, 0) * pose(0.4, 0, 0, 18));
}

TEST(TransformBuffer, RefusesExtrapolationAndNamesIt) {
  const TransformBuffer tf = robot();
  std::string error;
  EXPECT_FALSE(tf.lookup("odom", "velodyne", 11.5, &error));
  EXPECT_EQ(error, "extrapolation into the future: odom -> base_link is known until 11.000000, asked for 11.500000");
  EXPECT_FALSE(tf.lookup("odom", "velodyne", 9.0, &error));
  EXPECT_EQ(error, "extrapolation into the past: odom -> base_link is known from 10.000000, asked for 9.000000");
  TransformBufferOptions o;
  o.extrapolation_s = 0.6;
  TransformBuffer lenient(o);
  ASSERT_TRUE(lenient.set("odom", "base_link", 11.0, pose(2, 0, 0, 90), false));
  expect_near(*lenient.lookup("odom", "base_link", 11.5), pose(2, 0, 0, 90));
}

TEST(TransformBuffer, NamesUnknownAndDisconnectedFrames) {
  TransformBuffer tf = robot();
  std::string error;
  EXPECT_FALSE(tf.lookup("odom", "camera", 10.5, &error));
  EXPECT_EQ(error, "unknown frame 'camera'");
  ASSERT_TRUE(tf.set("world", "gnss", 0, pose(0, 0, 0, 0), true));
  EXPECT_FALSE(tf.lookup("odom", "gnss", 0, &error));
  EXPECT_EQ(error, "'odom' and 'gnss' are not connected (their roots are 'odom' and 'world')");
}

TEST(TransformBuffer, RefusesLoopsAndBadTransforms) {
  TransformBuffer tf = robot();
  std::string error;
  EXPECT_FALSE(tf.set("velodyne", "odom", 10, pose(0, 0, 0, 0), false, &error));
  EXPECT_EQ(error, "velodyne -> odom would close a loop (odom is an ancestor of velodyne)");
  EXPECT_FALSE(tf.set("imu", "imu", 10, pose(0, 0, 0, 0), false, &error));
  EXPECT_FALSE(tf.set("", "imu", 10, pose(0, 0, 0, 0), false, &error));
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.translation().x() = NAN;
  EXPECT_FALSE(tf.set("base_link", "imu", 10, nan, true, &error));
  EXPECT_EQ(error, "a transform base_link -> imu that is not finite");
  // Nothing refused changed what was there.
  expect_near(*tf.lookup("base_link", "imu", 0), pose(0, 0.1, 0.3, 0));
}

TEST(TransformBuffer, ForgetsOldHistoryAndTakesOutOfOrderStamps) {
  TransformBufferOptions o;
  o.history_s = 1.0;
  TransformBuffer tf(o);
  for (int k = 0; k <= 30; ++k) ASSERT_TRUE(tf.set("odom", "base_link", 0.1 * k, pose(0.1 * k, 0, 0, 0), false));
  EXPECT_FALSE(tf.lookup("odom", "base_link", 1.5));  // older than 3.0 - 1.0
  expect_near(*tf.lookup("odom", "base_link", 2.05), pose(2.05, 0, 0, 0), 1e-9);
  // A late sample goes in its place.
  ASSERT_TRUE(tf.set("odom", "base_link", 2.55, pose(9, 0, 0, 0), false));
  expect_near(*tf.lookup("odom", "base_link", 2.55), pose(9, 0, 0, 0));
  expect_near(*tf.lookup("odom", "base_link", 2.575), pose(0.5 * 9 + 0.5 * 2.6, 0, 0, 0), 1e-9);
}

// A looping recording (or sim time restarted): a transform older than the history kept starts the
// edge again, as tf2 clears its buffer when time jumps back, rather than being forgotten at once.
TEST(TransformBuffer, TheClockGoingBackStartsTheEdgeAgain) {
  TransformBufferOptions o;
  o.history_s = 1.0;
  TransformBuffer tf(o);
  for (int k = 0; k <= 30; ++k) ASSERT_TRUE(tf.set("odom", "base_link", 50 + 0.1 * k, pose(0.1 * k, 0, 0, 0), false));
  for (int k = 0; k <= 5; ++k) ASSERT_TRUE(tf.set("odom", "base_link", 50 + 0.1 * k, pose(-0.1 * k, 0, 0, 0), false));
  expect_near(*tf.lookup("odom", "base_link", 50.25), pose(-0.25, 0, 0, 0), 1e-9);
  EXPECT_FALSE(tf.lookup("odom", "base_link", 52.0));  // what was of the other time went
}

TEST(TransformBuffer, ReparentingStartsANewHistory) {
  TransformBuffer tf = robot();
  ASSERT_TRUE(tf.set("map", "base_link", 20, pose(7, 0, 0, 0), false));
  std::string error;
  EXPECT_FALSE(tf.lookup("odom", "base_link", 20, &error));
  expect_near(*tf.lookup("map", "velodyne", 20), pose(7, 0, 0, 0) * pose(1.2, 0, 1.8, 2));
  EXPECT_FALSE(tf.lookup("map", "velodyne", 10.5));  // the odom history went with the old parent
}

}  // namespace
}  // namespace ndtloc
