// UDP datagrams out of packet captures: classic pcap and pcapng (through libpcap), Ethernet (with VLAN
// tags), Linux cooked (SLL, SLL2) and raw IPv4 link layers, IPv4 fragments reassembled.
//
// Frames that are not IPv4 UDP are counted and passed over; a truncated or inconsistent frame is
// counted with its reason and skipped, never read past its captured length.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace ndtloc::io {

class PcapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct UdpDatagram {
  std::int64_t stamp_ns = 0;  // capture time of the frame that completed the datagram
  std::uint32_t src_ip = 0, dst_ip = 0;  // host byte order
  std::uint16_t src_port = 0, dst_port = 0;
  std::span<const std::byte> payload;  // valid until the next call of next()
};

struct PcapStats {
  std::size_t frames = 0;            // frames read
  std::size_t datagrams = 0;         // UDP datagrams returned
  std::size_t not_udp = 0;           // other link, network or transport protocols
  std::size_t filtered = 0;          // UDP on ports not asked for
  std::size_t fragments = 0;         // IPv4 fragments seen
  std::size_t incomplete = 0;        // fragmented datagrams dropped before they completed
  std::size_t malformed = 0;         // truncated or inconsistent headers
};

class PcapReader {
 public:
  // Throws PcapError naming the file when it cannot be opened or its link type is not supported.
  explicit PcapReader(const std::string& path);
  ~PcapReader();
  PcapReader(PcapReader&&) noexcept;
  PcapReader& operator=(PcapReader&&) noexcept;

  // Only datagrams to these destination ports (empty: all).
  void set_port_filter(std::vector<std::uint16_t> ports) { ports_ = std::move(ports); }

  // The next UDP datagram; false at the end of the capture. Throws PcapError when the file itself
  // is cut short or corrupt in a way libpcap reports.
  bool next(UdpDatagram& out);

  const PcapStats& stats() const { return stats_; }
  const std::string& path() const { return path_; }

 private:
  struct Handle;
  struct Fragments {
    std::vector<std::byte> data;
    std::vector<std::pair<std::size_t, std::size_t>> pieces;  // [begin, end) received
    std::size_t total = 0;                                    // known once the last fragment came
    std::size_t age = 0;
  };
  bool handle_ipv4(std::span<const std::byte> ip, std::int64_t stamp, UdpDatagram& out);
  bool handle_udp(std::span<const std::byte> udp, std::uint32_t src, std::uint32_t dst, std::int64_t stamp,
                  UdpDatagram& out);

  std::string path_;
  std::unique_ptr<Handle> handle_;
  int link_type_ = 0;
  std::vector<std::uint16_t> ports_;
  std::map<std::uint64_t, Fragments> fragments_;  // by (src, dst, id)
  std::vector<std::byte> reassembled_;
  std::size_t clock_ = 0;
  PcapStats stats_;
};

}  // namespace ndtloc::io
