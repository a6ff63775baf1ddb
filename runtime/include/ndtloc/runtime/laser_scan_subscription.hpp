// A sensor_msgs/LaserScan topic as scans (ndt.mode: 2d), the daemon's and ndt_scanmatcher's alike:
// each message's valid readings as a SensorScan in the scanner's frame (scan_of_laser_scan), handed
// over with the message's frame_id on the middleware's thread. A malformed scan is counted and
// said on stderr (once per reason in a row), and the subscription keeps going.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

class LaserScanSubscription {
 public:
  // `on_scan(scan, frame_id)` returns an error to count and say ("" when taken).
  using Callback = std::function<std::string(SensorScan&&, const std::string& frame_id)>;
  LaserScanSubscription(transport::Participant& participant, std::string_view topic, const transport::Qos& qos,
                        std::string log_name, Callback on_scan);

  std::uint64_t rejected() const { return state_->rejected; }

 private:
  struct State {
    std::string log_name;
    Callback callback;
    std::atomic<std::uint64_t> rejected{0};
    std::string said;  // the middleware's thread's
  };
  std::shared_ptr<State> state_;
  transport::Reader<sensor_msgs::msg::LaserScan> reader_;
};

}  // namespace ndtloc::runtime
