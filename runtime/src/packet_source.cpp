#include "ndtloc/runtime/packet_source.hpp"

#include <chrono>
#include <vector>

#include "ndtloc/drivers/udp.hpp"
#include "ndtloc/io/pcap.hpp"

namespace ndtloc::runtime {

void read_packets(const PacketSourceOptions& o, const std::function<bool()>& stop,
                  const std::function<bool(std::span<const std::byte>, std::int64_t)>& on_packet) {
  if (!o.pcap.empty()) {
    for (bool again = true; again && !stop();) {
      io::PcapReader pcap(o.pcap);
      pcap.set_port_filter(std::vector<std::uint16_t>{o.port});
      drivers::ReplayClock clock(o.speed);  // each pass paced from its own start
      io::UdpDatagram dg;
      std::uint64_t packets = 0;
      while (!stop() && pcap.next(dg)) {
        clock.wait(dg.stamp_ns);
        ++packets;
        if (!on_packet(dg.payload, dg.stamp_ns)) return;
      }
      again = o.loop && packets > 0;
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
