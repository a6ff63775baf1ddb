#include "ndtloc/io/pcap_writer.hpp"

#include <cstring>
#include <vector>

#include "ndtloc/io/pcap.hpp"

namespace ndtloc::io {
namespace {

void be16(unsigned char* p, std::uint16_t v) { p[0] = static_cast<unsigned char>(v >> 8), p[1] = static_cast<unsigned char>(v); }
void be32(unsigned char* p, std::uint32_t v) { be16(p, static_cast<std::uint16_t>(v >> 16)), be16(p + 2, static_cast<std::uint16_t>(v)); }

std::uint16_t ip_checksum(const unsigned char* h, std::size_t n) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 1 < n; i += 2) sum += (std::uint32_t{h[i]} << 8) | h[i + 1];
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum);
}

}  // namespace

PcapWriter::PcapWriter(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "wb")) {
  if (!file_) throw PcapError(path + ": cannot create");
  // Nanosecond-resolution magic, version 2.4, snaplen 65535, LINKTYPE_ETHERNET.
  const std::uint32_t header[6] = {0xa1b23c4d, 0x00040002, 0, 0, 65535, 1};
  if (std::fwrite(header, sizeof header, 1, file_) != 1) throw PcapError(path + ": write failed");
}

PcapWriter::~PcapWriter() {
  if (file_) std::fclose(file_);
}

void PcapWriter::frame(std::int64_t stamp_ns, std::span<const unsigned char> bytes) {
  const std::uint32_t record[4] = {static_cast<std::uint32_t>(stamp_ns / 1'000'000'000),
                                   static_cast<std::uint32_t>(stamp_ns % 1'000'000'000),
                                   static_cast<std::uint32_t>(bytes.size()), static_cast<std::uint32_t>(bytes.size())};
  if (std::fwrite(record, sizeof record, 1, file_) != 1 || std::fwrite(bytes.data(), bytes.size(), 1, file_) != 1)
    throw PcapError(path_ + ": write failed");
  ++frames_;
}

void PcapWriter::write(std::int64_t stamp_ns, std::uint32_t src_ip, std::uint16_t src_port, std::uint32_t dst_ip,
                       std::uint16_t dst_port, std::span<const std::byte> payload) {
  // The UDP datagram (checksum 0: not computed, allowed over IPv4), then IPv4 fragments of it.
  std::vector<unsigned char> udp(8 + payload.size());
  be16(&udp[0], src_port), be16(&udp[2], dst_port), be16(&udp[4], static_cast<std::uint16_t>(udp.size()));
  std::memcpy(udp.data() + 8, payload.data(), payload.size());
  constexpr std::size_t kMaxFragment = 1480;  // 1500-byte MTU less the IPv4 header, a multiple of 8
  const std::uint16_t id = ip_id_++;
  for (std::size_t offset = 0; offset < udp.size(); offset += kMaxFragment) {
    const std::size_t n = std::min(kMaxFragment, udp.size() - offset);
    const bool more = offset + n < udp.size();
    std::vector<unsigned char> f(14 + 20 + n, 0);
    // Ethernet: broadcast destination, a Velodyne-like source MAC, IPv4.
    std::memset(&f[0], 0xFF, 6);
    const unsigned char src_mac[6] = {0x60, 0x76, 0x88, 0x00, 0x00, 0x01};
    std::memcpy(&f[6], src_mac, 6);
    be16(&f[12], 0x0800);
    unsigned char* ip = &f[14];
    ip[0] = 0x45, ip[8] = 64, ip[9] = 17;  // version 4, 20-byte header; TTL; UDP
    be16(ip + 2, static_cast<std::uint16_t>(20 + n));
    be16(ip + 4, id);
    be16(ip + 6, static_cast<std::uint16_t>((more ? 0x2000 : 0) | (offset / 8)));
    be32(ip + 12, src_ip), be32(ip + 16, dst_ip);
    be16(ip + 10, ip_checksum(ip, 20));
    std::memcpy(ip + 20, udp.data() + offset, n);
    frame(stamp_ns, f);
  }
}

}  // namespace ndtloc::io
