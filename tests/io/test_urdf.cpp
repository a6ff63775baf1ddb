#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ndtloc/io/urdf.hpp"
#include "test_support.hpp"

namespace ndtloc::io {
namespace {

// A car as a robot_state_publisher user writes it: a lidar on a mast, an IMU, and a wheel that turns.
constexpr const char* kCar = R"(<?xml version="1.0"?>
<robot name="demo_car">
  <link name="base_link"/>
  <link name="mast"/>
  <link name="velodyne"/>
  <link name="imu_link"/>
  <link name="wheel_fl"/>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mast"/>
    <origin xyz="1.0 0 1.5" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="velodyne_joint" type="fixed">
    <parent link="mast"/>
    <child link="velodyne"/>
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>
  </joint>
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/>
    <child link="imu_link"/>
  </joint>
  <joint name="wheel_fl_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_fl"/>
    <origin xyz="1.4 0.8 0.3"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
)";

TEST(Urdf, ReadsLinksJointsAndOrigins) {
  const Urdf u = parse_urdf(kCar, "car.urdf");
  EXPECT_EQ(u.name, "demo_car");
  EXPECT_EQ(u.links.size(), 5u);
  ASSERT_EQ(u.joints.size(), 4u);
  EXPECT_EQ(u.joints[0].parent, "base_link");
  EXPECT_EQ(u.joints[0].child, "mast");
  EXPECT_TRUE(u.joints[0].parent_from_child.translation().isApprox(Eigen::Vector3d(1, 0, 1.5)));
  // A quarter turn about z: the child's x is the parent's y.
  EXPECT_TRUE((u.joints[0].parent_from_child.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  // rpy is about the fixed axes: Rz(y) Ry(p) Rx(r).
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_LT((u.joints[1].parent_from_child.linear() - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(u.joints[2].parent_from_child.isApprox(Eigen::Isometry3d::Identity()));  // no <origin>
  const auto fixed = fixed_joints(u);
  ASSERT_EQ(fixed.size(), 3u);  // not the wheel
  EXPECT_EQ(fixed[2].name, "imu_joint");
}

TEST(Urdf, WritesWhatItReads) {
  testing::TempDir dir;
  const Urdf u = parse_urdf(kCar, "car.urdf");
  write_urdf(dir.file("car.urdf"), u);
  const Urdf back = read_urdf(dir.file("car.urdf"));
  EXPECT_EQ(back.name, u.name);
  EXPECT_EQ(back.links, u.links);
  ASSERT_EQ(back.joints.size(), u.joints.size());
  for (std::size_t i = 0; i < u.joints.size(); ++i) {
    EXPECT_EQ(back.joints[i].name, u.joints[i].name);
    EXPECT_EQ(back.joints[i].type, u.joints[i].type);
    EXPECT_LT((back.joints[i].parent_from_child.matrix() - u.joints[i].parent_from_child.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

void expect_error(const std::string& xml, const std::string& message) {
  try {
    parse_urdf(xml, "bad.urdf");
    ADD_FAILURE() << "no error for: " << xml;
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(Urdf, NamesWhatIsWrong) {
  expect_error("<robot name=\"r\"><link name=\"a\"/>", "bad.urdf:1: not XML (XML_ERROR_PARSING)");
  expect_error("<model/>", "bad.urdf: no <robot> element: not a URDF");
  expect_error("<robot>\n<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint></robot>",
               "bad.urdf:3: joint 'j' needs a <parent link> and a <child link>");
  expect_error("<robot><link name=\"a\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
               "bad.urdf:1: joint 'j' names link 'b', which no <link> declares");
  expect_error("<robot><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"hinge\"><parent link=\"a\"/>"
               "<child link=\"b\"/></joint></robot>",
               "bad.urdf:1: joint 'j' has an unknown type 'hinge'");
  expect_error("<robot><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/>"
               "<child link=\"b\"/><origin xyz=\"1 2\"/></joint></robot>",
               "bad.urdf:1: <origin xyz=\"1 2\"> is not three numbers");
  expect_error("<robot><link/></robot>", "bad.urdf:1: a <link> has no name");
  try {
    read_urdf("/nonexistent/robot.urdf");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/robot.urdf: cannot open the robot description");
  }
}

}  // namespace
}  // namespace ndtloc::io
