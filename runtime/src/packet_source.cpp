#include "ndtloc/runtime/packet_source.hpp"

#include <chrono>
#include <vector>

#include "ndtloc/drivers/udp.hpp"
#include "ndtloc/io/pcap.hpp"

namespace ndtloc::runtime {

void read_packets(const PacketSourceOptions& o, const std::function<bool()>& stop,
                  const std::function<bool(std::span<const std::byte>, std::int64_t)>& on_packet) {
  if (!o.pcap.empty()) {
    io::PcapReader pcap(o.pcap);
    pcap.set_port_filter(std::vector<std::uint16_t>{o.port});
    drivers::ReplayClock clock(o.speed);
    io::UdpDatagram dg;
    while (!stop() && pcap.next(dg)) {
      clock.wait(dg.stamp_ns);
      if (!on_packet(dg.payload, dg.stamp_ns)) return;
    }
    return;
  }
  drivers::UdpReceiverOptions uo;
  uo.port = o.port;
  drivers::UdpReceiver udp(uo);
  drivers::ReceivedDatagram dg;
  while (!stop())
    if (udp.pop(dg, std::chrono::milliseconds(100)) && !on_packet(dg.payload, dg.stamp_ns)) return;
}

}  // namespace ndtloc::runtime
