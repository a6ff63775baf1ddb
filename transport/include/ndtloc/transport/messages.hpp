// The ROS 2 message types ndtloc speaks, as fastddsgen generates them from idl/ (plain data classes:
// std_msgs::msg::Header, sensor_msgs::msg::PointCloud2, ...). The X-macro lists each with its ROS
// type name, so code that must handle "any of them" (topic echo, explicit instantiations) is
// written once.
#pragma once

#include "builtin_interfaces/msg/Time.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "geometry_msgs/msg/PoseWithCovarianceStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "geometry_msgs/msg/TwistWithCovariance.h"
#include "nav_msgs/msg/Odometry.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/NavSatFix.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"

// X(C++ type, "pkg/msg/Name") for every message a topic may carry.
#define NDTLOC_TOPIC_MESSAGES(X)                                                \
  X(builtin_interfaces::msg::Time, "builtin_interfaces/msg/Time")               \
  X(std_msgs::msg::Header, "std_msgs/msg/Header")                               \
  X(std_msgs::msg::String, "std_msgs/msg/String")                               \
  X(geometry_msgs::msg::Point, "geometry_msgs/msg/Point")                       \
  X(geometry_msgs::msg::Vector3, "geometry_msgs/msg/Vector3")                   \
  X(geometry_msgs::msg::Quaternion, "geometry_msgs/msg/Quaternion")             \
  X(geometry_msgs::msg::Pose, "geometry_msgs/msg/Pose")                         \
  X(geometry_msgs::msg::PoseWithCovariance, "geometry_msgs/msg/PoseWithCovariance") \
  X(geometry_msgs::msg::PoseWithCovarianceStamped, "geometry_msgs/msg/PoseWithCovarianceStamped") \
  X(geometry_msgs::msg::Twist, "geometry_msgs/msg/Twist")                       \
  X(geometry_msgs::msg::TwistWithCovariance, "geometry_msgs/msg/TwistWithCovariance") \
  X(geometry_msgs::msg::Transform, "geometry_msgs/msg/Transform")               \
  X(geometry_msgs::msg::TransformStamped, "geometry_msgs/msg/TransformStamped") \
  X(sensor_msgs::msg::PointField, "sensor_msgs/msg/PointField")                 \
  X(sensor_msgs::msg::PointCloud2, "sensor_msgs/msg/PointCloud2")               \
  X(sensor_msgs::msg::Imu, "sensor_msgs/msg/Imu")                               \
  X(sensor_msgs::msg::NavSatStatus, "sensor_msgs/msg/NavSatStatus")             \
  X(sensor_msgs::msg::NavSatFix, "sensor_msgs/msg/NavSatFix")                   \
  X(tf2_msgs::msg::TFMessage, "tf2_msgs/msg/TFMessage")                         \
  X(nav_msgs::msg::Odometry, "nav_msgs/msg/Odometry")                           \
  X(diagnostic_msgs::msg::KeyValue, "diagnostic_msgs/msg/KeyValue")             \
  X(diagnostic_msgs::msg::DiagnosticStatus, "diagnostic_msgs/msg/DiagnosticStatus") \
  X(diagnostic_msgs::msg::DiagnosticArray, "diagnostic_msgs/msg/DiagnosticArray") \
  X(rmw_dds_common::msg::ParticipantEntitiesInfo, "rmw_dds_common/msg/ParticipantEntitiesInfo")
