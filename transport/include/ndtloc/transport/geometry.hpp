// geometry_msgs and builtin_interfaces values <-> Eigen and nanoseconds.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "builtin_interfaces/msg/Time.h"
#include "std_msgs/msg/Header.h"
#include "geometry_msgs/msg/Pose.h"
#include "geometry_msgs/msg/PoseWithCovariance.h"
#include "geometry_msgs/msg/Transform.h"
#include "geometry_msgs/msg/TransformStamped.h"

namespace ndtloc::transport {

// Nanoseconds since the epoch <-> Time (sec may be negative; nanosec is always in [0, 1e9)).
builtin_interfaces::msg::Time to_time(std::int64_t ns);
std::int64_t to_nanoseconds(const builtin_interfaces::msg::Time& t);
// The wall clock, in nanoseconds since the epoch: the stamp of what a node makes now.
std::int64_t now_ns();
// A header in `frame_id`, stamped now.
std_msgs::msg::Header header_now(const std::string& frame_id);

geometry_msgs::msg::Pose to_pose(const Eigen::Isometry3d& pose);
geometry_msgs::msg::Transform to_transform(const Eigen::Isometry3d& pose);
// The quaternion is normalised; a zero quaternion (an unset message) reads as the identity rotation.
Eigen::Isometry3d to_isometry(const geometry_msgs::msg::Pose& pose);
Eigen::Isometry3d to_isometry(const geometry_msgs::msg::Transform& transform);

// Row-major 6x6 over (x, y, z, rotation about x, y, z), as the message carries it.
std::array<double, 36> to_covariance(const Eigen::Matrix<double, 6, 6>& c);
Eigen::Matrix<double, 6, 6> to_matrix(const std::array<double, 36>& c);

geometry_msgs::msg::TransformStamped to_transform_stamped(const Eigen::Isometry3d& parent_from_child,
                                                          std::int64_t stamp_ns, const std::string& parent,
                                                          const std::string& child);

}  // namespace ndtloc::transport
