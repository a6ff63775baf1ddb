// robot_localization's parameters (ekf_node / ukf_node's `ros__parameters`, or the daemon's
// `fusion:` section, which has the same keys), read into the filter's options and its inputs.
#pragma once

#include <string>
#include <vector>

#include "ndtloc/core/fusion/inputs.hpp"
#include "ndtloc/core/fusion/state_estimator.hpp"
#include "ndtloc/runtime/ros_parameters.hpp"

namespace ndtloc::runtime {

enum class FusionInputKind { Odometry, Twist, Imu, Pose };

struct FusionInput {
  FusionInputKind kind = FusionInputKind::Odometry;
  std::string name;   // "odom0", "imu1", ...
  std::string topic;  // the parameter's value
  fusion::InputConfig config;
  int queue_size = 1;
};

struct FusionConfig {
  fusion::EstimatorOptions estimator;
  double frequency = 30;
  std::string map_frame = "map", odom_frame = "odom", base_link_frame = "base_link", world_frame = "odom";
  bool publish_tf = true;
  bool publish_acceleration = false;
  bool predict_to_current_time = false;
  bool print_diagnostics = true;
  double transform_time_offset = 0, transform_timeout = 0;
  std::vector<FusionInput> inputs;     // in the order odom, twist, imu, pose; by number
  std::vector<std::string> unknown_keys;  // present in the file, not known to robot_localization or us
  bool is_map_instance() const { return world_frame == map_frame; }
};

// Throws std::runtime_error naming the file, node and key for a value of the wrong type or size.
FusionConfig read_fusion_config(const RosParameters& parameters);

// The first section of a ROS 2 parameter file that configures a filter (one with an input such as
// `odom0`, or a `filter_type`); empty when none does.
std::string first_filter_node(const std::string& file);
// Every section that configures a filter, in file order.
std::vector<std::string> filter_nodes(const std::string& file);

}  // namespace ndtloc::runtime
