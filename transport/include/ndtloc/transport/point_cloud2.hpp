// sensor_msgs/PointCloud2 <-> core PointCloud, for any field layout a ROS driver produces (offsets,
// INT8..FLOAT64, count, padding in point_step and row_step, big-endian data, organized clouds); the
// layout itself is read by core/packed_cloud, which recordings share.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <span>

#include <Eigen/Core>

#include "ndtloc/core/packed_cloud.hpp"
#include "ndtloc/core/point_cloud.hpp"
#include "sensor_msgs/msg/PointCloud2.h"

namespace ndtloc::transport {

// The cloud in a message, or nullopt with `error` saying what does not add up (data shorter than
// row_step * height, a field outside point_step, an unknown datatype, ...). Never reads out of
// bounds. Fields keep their scalar type; organized messages give organized clouds.
std::optional<PointCloud> to_point_cloud(const sensor_msgs::msg::PointCloud2& message, std::string& error);

// A dense little-endian message of the cloud's fields, packed in field order (no padding).
// Throws std::invalid_argument for 64-bit integer fields, which PointCloud2 cannot carry.
sensor_msgs::msg::PointCloud2 to_point_cloud2(const PointCloud& cloud, const std_msgs::msg::Header& header);

// x, y, z (float32) points, optionally moved by `transform` on the way: what the pipeline publishes.
sensor_msgs::msg::PointCloud2 to_point_cloud2(std::span<const Eigen::Vector3f> points, const std_msgs::msg::Header& header,
                                              const Eigen::Matrix4f& transform = Eigen::Matrix4f::Identity());
// The same into a message kept from scan to scan: its buffers are reused, nothing allocated once warm.
void to_point_cloud2(std::span<const Eigen::Vector3f> points, const std_msgs::msg::Header& header,
                     const Eigen::Matrix4f& transform, sensor_msgs::msg::PointCloud2& out);

// PointField datatypes (core/packed_cloud), named here as well for the transport's users.
using ndtloc::point_field_datatype;
using ndtloc::scalar_type_of_datatype;

}  // namespace ndtloc::transport
