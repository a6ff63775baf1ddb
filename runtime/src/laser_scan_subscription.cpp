#include "ndtloc/runtime/laser_scan_subscription.hpp"

#include <cstdio>

#include "ndtloc/transport/laser_scan.hpp"

namespace ndtloc::runtime {

LaserScanSubscription::LaserScanSubscription(transport::Participant& participant, std::string_view topic,
                                             const transport::Qos& qos, std::string log_name, Callback on_scan)
    : state_(std::make_shared<State>()) {
  state_->log_name = std::move(log_name);
  state_->callback = std::move(on_scan);
  reader_ = participant.reader<sensor_msgs::msg::LaserScan>(
      topic, qos, [state = state_, topic = std::string(topic)](const sensor_msgs::msg::LaserScan& m, const transport::ReceiveInfo&) {
        std::string error;
        auto scan = scan_of_laser_scan(transport::to_laser_scan(m), error);
        if (scan) error = state->callback(std::move(*scan), m.header().frame_id());
        if (error.empty()) {
          state->said.clear();
          return;
        }
        ++state->rejected;
        if (error != state->said)
          std::fprintf(stderr, "%s: %s: skipped a LaserScan: %s\n", state->log_name.c_str(), topic.c_str(), error.c_str());
        state->said = std::move(error);
      });
}

}  // namespace ndtloc::runtime
