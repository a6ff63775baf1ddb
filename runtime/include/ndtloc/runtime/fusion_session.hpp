// One robot_localization filter instance: readings from its inputs (frames resolved through a TF
// buffer), the estimator, and what it publishes (the estimate in world_frame, odom -> base_link or
// map -> odom). The same object runs in `ndtloc fuse` (a recording, as fast as it can), in
// ekf_node / ukf_node and in the daemon's fusion section.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ndtloc/core/fusion/inputs.hpp"
#include "ndtloc/core/fusion/state_estimator.hpp"
#include "ndtloc/core/transform_buffer.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/runtime/fusion_config.hpp"

namespace ndtloc::runtime {

// Readings that never reached the filter, by reason (the estimator counts the rest).
struct InputRefusals {
  std::uint64_t no_transform = 0, not_finite = 0, bad_covariance = 0;
  std::uint64_t total() const { return no_transform + not_finite + bad_covariance; }
};

// An input's invalid readings as reported: the estimator's and those refused before it.
inline std::uint64_t invalid_count(const fusion::InputCounters& c, const InputRefusals& r) {
  return c.invalid + r.not_finite + r.bad_covariance;
}

struct FusionOutput {
  fusion::FilterState state;  // in world_frame, of base_link_frame
  // world_frame is map: map -> odom from the estimate and odom -> base_link (from TF); empty when
  // that transform is not known.
  std::optional<Eigen::Isometry3d> map_from_odom;
  Eigen::Isometry3d world_from_base() const;
};

// A message's frame as tf2 names it: a leading slash dropped ("/gps" is "gps"); `fallback` when empty.
std::string tf_frame(const std::string& frame, const std::string& fallback = "");

// target <- source at a stamp (seconds), or empty: a TransformBuffer's or a TF listener's lookup.
using TransformLookup =
    std::function<std::optional<Eigen::Isometry3d>(const std::string& target, const std::string& source, double stamp)>;
TransformLookup lookup_in(const TransformBuffer& tf);  // `tf` must outlive the lookup

class FusionSession {
 public:
  // `lookup` resolves the sensors' frames to base_link (static ones), and for a map instance
  // odom -> base_link.
  FusionSession(FusionConfig config, TransformLookup lookup);

  const FusionConfig& config() const { return config_; }

  // The message as input `input` (an index into config().inputs); the message's type must suit the
  // input's kind (odom: Odometry, imu: Imu, pose: PoseWithCovarianceStamped, twist:
  // TwistWithCovarianceStamped). False when the input does not take this type.
  bool add(int input, const io::msg::Odometry& m);
  bool add(int input, const io::msg::Imu& m);
  bool add(int input, const io::msg::PoseWithCovarianceStamped& m);
  bool add(int input, const io::msg::TwistWithCovarianceStamped& m);
  // robot_localization's set_pose: the estimate becomes this pose (in world_frame) with its
  // covariance, at rest; the history before it is forgotten.
  void set_pose(const io::msg::PoseWithCovarianceStamped& m);
  // The input whose topic is `topic`, or -1.
  int input_of(const std::string& topic) const;

  // Runs the filter to `now` (seconds on the filter's clock). True when there is an estimate.
  bool update(double now);
  std::optional<FusionOutput> output() const;
  // A tick of the filter's timer: update(now), then the estimate when it is later than the last one
  // a tick gave (what a filter publishes; an estimate that did not move is not sent again).
  std::optional<FusionOutput> tick(double now);

  const fusion::StateEstimator& estimator() const { return estimator_; }
  const std::vector<InputRefusals>& refusals() const { return refusals_; }

 private:
  std::optional<Eigen::Isometry3d> lookup(const std::string& target, const std::string& source, double stamp) const;
  void submit(const fusion::PreparedInput& p, int input);
  // prepare(target <- frame) submitted, or a refusal when the frames do not resolve.
  template <class Prepare>
  void through(int input, const std::string& target, const std::string& frame, double stamp, Prepare&& prepare);

  FusionConfig config_;
  TransformLookup tf_;
  fusion::StateEstimator estimator_;
  std::vector<fusion::InputMemory> memory_;
  std::vector<InputRefusals> refusals_;
  double last_tick_stamp_ = -1;
};

// Conversions from messages to the filter's readings (ROS' covariance order is the state's).
fusion::PoseReading to_reading(const io::msg::Header& h, const io::msg::PoseWithCovariance& p);
fusion::TwistReading to_reading(const io::msg::Header& h, const io::msg::TwistWithCovariance& t);
fusion::ImuReading to_reading(const io::msg::Imu& m);

}  // namespace ndtloc::runtime
