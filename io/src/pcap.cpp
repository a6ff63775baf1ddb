#include "ndtloc/io/pcap.hpp"

#include <algorithm>
#include <cstring>

#include <pcap/pcap.h>

namespace ndtloc::io {
namespace {

std::uint16_t be16(const std::byte* p) {
  return static_cast<std::uint16_t>((std::to_integer<unsigned>(p[0]) << 8) | std::to_integer<unsigned>(p[1]));
}
std::uint32_t be32(const std::byte* p) { return (std::uint32_t{be16(p)} << 16) | be16(p + 2); }

constexpr int kLinkEthernet = 1, kLinkRaw = 101, kLinkIpv4 = 228, kLinkSll = 113, kLinkSll2 = 276, kLinkNull = 0;
constexpr std::size_t kMaxPendingDatagrams = 64;  // fragmented datagrams waiting for their pieces

}  // namespace

struct PcapReader::Handle {
  pcap_t* pcap = nullptr;
  ~Handle() {
    if (pcap) pcap_close(pcap);
  }
};

PcapReader::PcapReader(const std::string& path) : path_(path), handle_(std::make_unique<Handle>()) {
  char err[PCAP_ERRBUF_SIZE] = {0};
  handle_->pcap = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  if (!handle_->pcap) throw PcapError(path + ": cannot open capture: " + err);
  link_type_ = pcap_datalink(handle_->pcap);
  switch (link_type_) {
    case kLinkEthernet: case kLinkRaw: case kLinkIpv4: case kLinkSll: case kLinkSll2: case kLinkNull: break;
    default:
      throw PcapError(path + ": link type " + std::to_string(link_type_) + " (" +
                      (pcap_datalink_val_to_name(link_type_) ? pcap_datalink_val_to_name(link_type_) : "?") +
                      ") is not supported (Ethernet, Linux cooked or raw IP)");
  }
}

PcapReader::~PcapReader() = default;
PcapReader::PcapReader(PcapReader&&) noexcept = default;
PcapReader& PcapReader::operator=(PcapReader&&) noexcept = default;

bool PcapReader::next(UdpDatagram& out) {
  for (;;) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(handle_->pcap, &header, &data);
    if (rc == PCAP_ERROR_BREAK) return false;  // end of file
    if (rc != 1) throw PcapError(path_ + ": " + pcap_geterr(handle_->pcap));
    ++stats_.frames;
    const std::span<const std::byte> frame(reinterpret_cast<const std::byte*>(data), header->caplen);
    const std::int64_t stamp = std::int64_t{header->ts.tv_sec} * 1000000000 + header->ts.tv_usec;  // nano precision
    std::size_t at = 0;
    std::uint16_t ethertype = 0x0800;
    switch (link_type_) {
      case kLinkEthernet:
        if (frame.size() < 14) { ++stats_.malformed; continue; }
        ethertype = be16(frame.data() + 12);
        at = 14;
        while ((ethertype == 0x8100 || ethertype == 0x88A8) && frame.size() >= at + 4) {  // VLAN tags
          ethertype = be16(frame.data() + at + 2);
          at += 4;
        }
        break;
      case kLinkSll:
        if (frame.size() < 16) { ++stats_.malformed; continue; }
        ethertype = be16(frame.data() + 14);
        at = 16;
        break;
      case kLinkSll2:
        if (frame.size() < 20) { ++stats_.malformed; continue; }
        ethertype = be16(frame.data());
        at = 20;
        break;
      case kLinkNull:
        if (frame.size() < 4) { ++stats_.malformed; continue; }
        at = 4;  // host-order address family; IPv4 is checked by the version nibble below
        break;
      default:
        break;  // raw IPv4
    }
    if (ethertype != 0x0800) {
      ++stats_.not_udp;
      continue;
    }
    if (handle_ipv4(frame.subspan(at), stamp, out)) return true;
  }
}

bool PcapReader::handle_ipv4(std::span<const std::byte> ip, std::int64_t stamp, UdpDatagram& out) {
  if (ip.size() < 20 || (std::to_integer<unsigned>(ip[0]) >> 4) != 4) {
    ++stats_.malformed;
    return false;
  }
  const std::size_t ihl = (std::to_integer<unsigned>(ip[0]) & 0x0F) * 4u;
  const std::size_t total = be16(ip.data() + 2);
  if (ihl < 20 || total < ihl || total > ip.size()) {
    ++stats_.malformed;  // header lies, or the capture was cut (snaplen)
    return false;
  }
  if (std::to_integer<unsigned>(ip[9]) != 17) {
    ++stats_.not_udp;
    return false;
  }
  const std::uint32_t src = be32(ip.data() + 12), dst = be32(ip.data() + 16);
  const std::uint16_t flags = be16(ip.data() + 6);
  const bool more = flags & 0x2000;
  const std::size_t offset = std::size_t{flags & 0x1FFFu} * 8;
  const std::span<const std::byte> body = ip.subspan(ihl, total - ihl);
  if (!more && offset == 0) return handle_udp(body, src, dst, stamp, out);

  // A fragment: collect the pieces of (src, dst, id) until they cover the datagram.
  ++stats_.fragments;
  const std::uint64_t key = (std::uint64_t{src} << 32 ^ dst) * 0x9E3779B97F4A7C15ull ^ be16(ip.data() + 4);
  Fragments& f = fragments_[key];
  f.age = ++clock_;
  if (offset + body.size() > 65535) {
    ++stats_.malformed;
    fragments_.erase(key);
    return false;
  }
  if (f.data.size() < offset + body.size()) f.data.resize(offset + body.size());
  std::memcpy(f.data.data() + offset, body.data(), body.size());
  f.pieces.emplace_back(offset, offset + body.size());
  if (!more) f.total = offset + body.size();
  bool complete = false;
  if (f.total != 0) {
    std::sort(f.pieces.begin(), f.pieces.end());
    std::size_t covered = 0;
    for (const auto& [b, e] : f.pieces) {
      if (b > covered) break;
      covered = std::max(covered, e);
    }
    complete = covered >= f.total;
  }
  if (complete) {
    reassembled_.assign(f.data.begin(), f.data.begin() + static_cast<std::ptrdiff_t>(f.total));
    fragments_.erase(key);
    return handle_udp(reassembled_, src, dst, stamp, out);
  }
  if (fragments_.size() > kMaxPendingDatagrams) {  // drop the oldest incomplete datagram
    auto oldest = std::min_element(fragments_.begin(), fragments_.end(),
                                   [](const auto& a, const auto& b) { return a.second.age < b.second.age; });
    fragments_.erase(oldest);
    ++stats_.incomplete;
  }
  return false;
}

bool PcapReader::handle_udp(std::span<const std::byte> udp, std::uint32_t src, std::uint32_t dst, std::int64_t stamp,
                            UdpDatagram& out) {
  if (udp.size() < 8) {
    ++stats_.malformed;
    return false;
  }
  const std::size_t length = be16(udp.data() + 4);
  if (length < 8 || length > udp.size()) {
    ++stats_.malformed;
    return false;
  }
  const std::uint16_t dst_port = be16(udp.data() + 2);
  if (!ports_.empty() && std::find(ports_.begin(), ports_.end(), dst_port) == ports_.end()) {
    ++stats_.filtered;
    return false;
  }
  out.stamp_ns = stamp;
  out.src_ip = src;
  out.dst_ip = dst;
  out.src_port = be16(udp.data());
  out.dst_port = dst_port;
  out.payload = udp.subspan(8, length - 8);
  ++stats_.datagrams;
  return true;
}

}  // namespace ndtloc::io
