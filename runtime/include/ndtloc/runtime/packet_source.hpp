// Where a sensor's UDP packets come from: a capture replayed at the pace of its stamps (or faster,
// or as fast as possible), or a live socket. One loop for the daemon's receive thread and the
// lidar_driver node.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

namespace ndtloc::runtime {

struct PacketSourceOptions {
  std::string pcap;        // a capture (pcap or pcapng); empty: live UDP
  double speed = 1.0;      // capture: factor of real time, 0 = as fast as possible
  std::uint16_t port = 0;  // the sensor's lidar port: the capture's packets to it, or the socket's
  bool loop = false;       // capture: again from its start when it ends (its stamps go back), until stopped
};

// Calls on_packet(payload, stamp_ns) for every packet until the capture ends (looping: never; a
// capture with no packet for the port ends all the same), on_packet returns
// false, or stop() is true (checked at least every 100 ms on a quiet socket). Throws
// std::runtime_error (or std::system_error) when the capture or the socket cannot be opened.
void read_packets(const PacketSourceOptions& options, const std::function<bool()>& stop,
                  const std::function<bool(std::span<const std::byte>, std::int64_t)>& on_packet);

}  // namespace ndtloc::runtime
