// The frames of a robot description (URDF): its links and the joints between them, each joint's
// origin as parent_link <- child_link at the joint's zero. Fixed joints are the static frames a
// robot_state_publisher puts on /tf_static (base_link -> velodyne, base_link -> imu, ...); the
// others move with /joint_states and are listed, not resolved.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace ndtloc::io {

struct UrdfJoint {
  std::string name, type;  // type: fixed, revolute, continuous, prismatic, floating, planar
  std::string parent, child;
  Eigen::Isometry3d parent_from_child = Eigen::Isometry3d::Identity();  // <origin xyz rpy>
};

struct Urdf {
  std::string name;
  std::vector<std::string> links;
  std::vector<UrdfJoint> joints;
};

// Throws std::runtime_error naming the file, the line and what is wrong (not XML, no <robot>, a
// joint without parent or child, a link no <link> declares, an origin that is not three numbers).
Urdf read_urdf(const std::string& path);
Urdf parse_urdf(std::string_view xml, const std::string& source_name);

// A URDF of these links and joints (origins as xyz and fixed-axis rpy). Throws naming the file.
void write_urdf(const std::string& path, const Urdf& urdf);

// The fixed joints only: the static part of the robot's frame tree.
std::vector<UrdfJoint> fixed_joints(const Urdf& urdf);

}  // namespace ndtloc::io
