// A robot_localization filter on the graph: its inputs subscribed (odomN, twistN, imuN, poseN with
// the depth of `*_queue_size`), /tf and /tf_static for the frames, and at `frequency` the estimate
// published as robot_localization does: /odometry/filtered, /accel/filtered (publish_acceleration),
// TF world_frame -> base_link (an odom instance) or map -> odom (a map instance), and /diagnostics
// with each input's counts once a second. /set_pose resets the estimate. ekf_node, ukf_node and the
// daemon's fusion section all run this.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ndtloc/runtime/fusion_session.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

struct FusionNodeOptions {
  FusionConfig config;
  std::string node_name = "ekf_filter_node";  // in /diagnostics
  bool use_sim_time = false;  // the filter's clock from /clock (as a bag played with --clock gives it)
  std::string odometry_topic = "/odometry/filtered";
  std::string acceleration_topic = "/accel/filtered";
  std::string diagnostics_topic = "/diagnostics";
  std::string set_pose_topic = "/set_pose";
  // Inputs on these topics are not subscribed: their owner hands them over with add() (the daemon's
  // own NDT pose, in-process).
  std::vector<std::string> in_process_topics;
  // Nothing is fused or published before the first set_pose (the daemon's NDT-corrected filters
  // start at the first NDT pose, not at the map's origin).
  bool wait_for_set_pose = false;
  // Each estimate published, on the filter's thread (the daemon streams them to a file).
  std::function<void(const FusionOutput&)> on_output;
};

class FusionNode {
 public:
  // Subscribes and starts the filter's thread.
  FusionNode(transport::Participant& participant, FusionNodeOptions options);
  ~FusionNode();  // stops the thread
  FusionNode(const FusionNode&) = delete;
  FusionNode& operator=(const FusionNode&) = delete;

  // A measurement handed over in-process (any thread), as input `input`; set_pose as /set_pose.
  void add(int input, const io::msg::PoseWithCovarianceStamped& m);
  void set_pose(const io::msg::PoseWithCovarianceStamped& m);

  std::optional<FusionOutput> latest() const;
  std::uint64_t published() const;
  // Each input's counts (estimator and refusals), as /diagnostics says them.
  std::string counts_text() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace ndtloc::runtime
