// pcap and pcapng captures through libpcap and our Ethernet / VLAN / IPv4 fragment / UDP layers.
#include "fuzz_support.hpp"
#include "ndtloc/io/pcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = ndtloc::fuzz::as_file(ndtloc::fuzz::bytes(data, size), ".pcap");
  ndtloc::fuzz::refuses_or_reads([&] {
    ndtloc::io::PcapReader reader(path);
    ndtloc::io::UdpDatagram d;
    for (int i = 0; i < 10000 && reader.next(d); ++i) {
    }
  });
  return 0;
}
