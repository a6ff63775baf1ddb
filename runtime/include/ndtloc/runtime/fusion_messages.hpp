// The fusion nodes' DDS messages: subscribed ones into io's message structs, which FusionSession and
// NavSatTransform take from recordings and the graph alike; their results out as ROS messages.
#pragma once

#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/runtime/fusion_session.hpp"
#include "ndtloc/transport/messages.hpp"

namespace ndtloc::runtime::detail {

io::msg::Odometry from_dds(const nav_msgs::msg::Odometry& m);
io::msg::Imu from_dds(const sensor_msgs::msg::Imu& m);
io::msg::PoseWithCovarianceStamped from_dds(const geometry_msgs::msg::PoseWithCovarianceStamped& m);
io::msg::TwistWithCovarianceStamped from_dds(const geometry_msgs::msg::TwistWithCovarianceStamped& m);
io::msg::NavSatFix from_dds(const sensor_msgs::msg::NavSatFix& m);
void to_dds(const io::msg::Odometry& m, nav_msgs::msg::Odometry& out);
void to_dds(const io::msg::NavSatFix& m, sensor_msgs::msg::NavSatFix& out);

// nav_msgs/Odometry of the estimate (pose in world_frame, twist in base_link; the covariances are
// the state's pose and twist blocks), filled in place.
void to_odometry(const FusionOutput& o, const FusionConfig& c, nav_msgs::msg::Odometry& out);
// The body-frame acceleration and its covariance (angular acceleration is not estimated: zero, with
// a large variance).
void to_acceleration(const FusionOutput& o, const FusionConfig& c, geometry_msgs::msg::AccelWithCovarianceStamped& out);

}  // namespace ndtloc::runtime::detail
