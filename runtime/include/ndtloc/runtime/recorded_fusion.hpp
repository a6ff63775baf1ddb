// A filter over a recording as fast as it can (`ndtloc fuse`): the bag's messages on the filter's
// input topics, its /tf and /tf_static and given static transforms; the recording's log time is the
// filter's clock (as `ros2 bag play --clock` gives ekf_node with use_sim_time), the filter runs at
// its `frequency` on that clock.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ndtloc/io/bag.hpp"
#include "ndtloc/runtime/fusion_session.hpp"
#include "ndtloc/runtime/static_transform.hpp"

namespace ndtloc::runtime {

struct RecordedFusionOptions {
  std::string bag;
  FusionConfig config;
  std::vector<StaticTransform> static_transforms;
  // Called with each new estimate (a stamp later than the last one), at the filter's rate.
  std::function<void(const FusionOutput&)> on_output;
  std::function<void(double done_s, double total_s)> on_progress;
};

struct RecordedInputReport {
  std::string name, topic;
  std::uint64_t messages = 0;   // messages read from the recording
  std::uint64_t malformed = 0;  // messages that did not decode (named in `warnings`, once per input)
  fusion::InputCounters counters;  // measurements: a message gives up to three (an IMU's parts)
  InputRefusals refusals;
};

struct RecordedFusionReport {
  std::optional<FusionOutput> final;
  std::vector<RecordedInputReport> inputs;
  std::uint64_t outputs = 0;
  std::uint64_t time_jumps = 0;
  std::vector<std::string> warnings;
};

RecordedFusionReport fuse_recording(const RecordedFusionOptions& options);

// A recorded message of `topic` (its type and encoding) to input `input`: false when the input does
// not take that type. Throws io::msg::MessageError when it does not decode.
bool add_recorded(FusionSession& session, int input, const io::BagTopic& topic, std::span<const std::byte> data);
// A recorded /tf or /tf_static message into `tf` (frames as tf2 names them). Throws
// io::msg::MessageError when it does not decode.
void set_recorded_transforms(TransformBuffer& tf, const io::BagTopic& topic, std::span<const std::byte> data);

}  // namespace ndtloc::runtime
