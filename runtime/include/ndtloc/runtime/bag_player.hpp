// A recording published over DDS at its own pace (`ndtloc bag play`): ROS 2 names, the QoS its
// publishers offered, ROS 1 messages transcoded to CDR, /clock with the playback time for
// use_sim_time consumers. How far each message went out behind its due time is kept as running
// statistics (the pacing error bench/ reports).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/qos.hpp"

namespace ndtloc::runtime {

struct BagPlayOptions {
  std::string path;
  double rate = 1.0;                 // factor of the recording's pace; 0 = as fast as possible
  std::vector<std::string> topics;   // only these (empty: all)
  bool loop = false;                 // again from the start, until stopped
  bool clock = false;                // publish /clock
  double clock_hz = 40;
  double discovery_wait_s = 1.0;     // for subscribers already up to match before the first message
};

struct BagPlayReport {
  std::uint64_t played = 0, refused = 0;          // written; not decodable or not sent
  Statistics late_ms;                              // publish time after the due time, per message
  std::vector<std::string> skipped_topics;         // "name (type): why"
};

// Where a recorded topic's messages go, as CDR: false when one could not be taken.
using CdrSink = std::function<bool(std::span<const std::byte> cdr)>;
// The sink for a topic (`ros2_type`: its ROS 2 type name), or an empty one to skip the topic with
// `why_not` said.
using SinkFor = std::function<CdrSink(const io::BagTopic& topic, const std::string& ros2_type, std::string& why_not)>;

// The recording at its pace (options.rate; topics, loop and stop as play_bag), every message as CDR
// (ROS 1 transcoded) to its topic's sink; `tick(playback time)` is called between messages while
// waiting, at clock_hz, when options.clock. Throws io::BagError for a recording that cannot be opened.
BagPlayReport pace_bag(const BagPlayOptions& options, const SinkFor& sink_for, const std::function<bool()>& stop,
                       const std::function<void(std::int64_t playback_ns)>& tick = {});

// The QoS a recorded topic's publisher offered (rosbag2's offered_qos_profiles), else ROS 2's for it by name.
transport::Qos recorded_qos(const io::BagTopic& topic);

// Plays over DDS until the recording ends (or, looping, until stop() is true). Throws io::BagError
// for a recording that cannot be opened.
BagPlayReport play_bag(transport::Participant& participant, const BagPlayOptions& options, const std::function<bool()>& stop);

}  // namespace ndtloc::runtime
