// What a fusion instance publishes, as robot_localization does: the estimate on /odometry/filtered,
// /accel/filtered (publish_acceleration), TF (world_frame -> base_link for an odom instance,
// map -> odom for a map instance; publish_tf) and the inputs' counts on /diagnostics. One piece for
// FusionNode (ekf_node, ukf_node) and the daemon's fusion section; its messages are reused.
#pragma once

#include <string>

#include "ndtloc/runtime/fusion_session.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

struct FusionTopics {
  std::string odometry = "/odometry/filtered";
  std::string acceleration = "/accel/filtered";
  std::string diagnostics = "/diagnostics";
};

class FusionPublisher {
 public:
  // `name` names the DiagnosticStatus ("<name>: filter").
  FusionPublisher(transport::Participant& participant, const FusionConfig& config, const FusionTopics& topics,
                  std::string name);

  void publish(const FusionOutput& out);
  // The session's counts; the caller holds whatever guards the session.
  void publish_diagnostics(double stamp, const FusionSession& session);

 private:
  FusionConfig config_;
  std::string name_;
  transport::Writer<nav_msgs::msg::Odometry> odometry_writer_;
  transport::Writer<geometry_msgs::msg::AccelWithCovarianceStamped> acceleration_writer_;
  transport::Writer<tf2_msgs::msg::TFMessage> tf_writer_;
  transport::Writer<diagnostic_msgs::msg::DiagnosticArray> diagnostics_writer_;
  nav_msgs::msg::Odometry odometry_;
  geometry_msgs::msg::AccelWithCovarianceStamped acceleration_;
  tf2_msgs::msg::TFMessage tf_;
};

// Each input's counts in one line ("odom0: used 3952, rejected 0, ..."), as /diagnostics has them.
std::string counts_text(const FusionSession& session);

}  // namespace ndtloc::runtime
