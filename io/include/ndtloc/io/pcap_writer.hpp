// Writes UDP datagrams as a classic pcap capture (nanosecond stamps, Ethernet, IPv4), fragmenting
// datagrams larger than one 1500-byte frame as a sensor's network stack would. What PcapReader and
// Wireshark, tcpdump or VeloView read.
#pragma once

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

namespace ndtloc::io {

class PcapWriter {
 public:
  // Throws PcapError (pcap.hpp) naming the file when it cannot be created.
  explicit PcapWriter(const std::string& path);
  ~PcapWriter();
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  // Addresses in host byte order (e.g. 192.168.1.201 = 0xC0A801C9).
  void write(std::int64_t stamp_ns, std::uint32_t src_ip, std::uint16_t src_port, std::uint32_t dst_ip,
             std::uint16_t dst_port, std::span<const std::byte> payload);
  std::size_t frames() const { return frames_; }

 private:
  void frame(std::int64_t stamp_ns, std::span<const unsigned char> bytes);
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint16_t ip_id_ = 1;
  std::size_t frames_ = 0;
};

}  // namespace ndtloc::io
