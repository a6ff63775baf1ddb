// PcapReader on captures written by the test: link layers, VLAN, IPv4 fragments in any order,
// port filter, malformed frames; and on the real captures when ../shared is there.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "ndtloc/io/pcap.hpp"
#include "ndtloc/io/pcap_writer.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

void put16(std::vector<unsigned char>& v, std::size_t at, unsigned x) { v[at] = x >> 8, v[at + 1] = x & 0xFF; }

// An IPv4 packet carrying (part of) a UDP datagram.
std::vector<unsigned char> ipv4(const std::vector<unsigned char>& body, unsigned id, unsigned offset, bool more,
                                unsigned proto = 17) {
  std::vector<unsigned char> p(20 + body.size());
  p[0] = 0x45;
  put16(p, 2, static_cast<unsigned>(p.size()));
  put16(p, 4, id);
  put16(p, 6, (more ? 0x2000 : 0) | (offset / 8));
  p[8] = 64, p[9] = static_cast<unsigned char>(proto);
  p[12] = 192, p[13] = 168, p[14] = 1, p[15] = 201;
  p[16] = 192, p[17] = 168, p[18] = 1, p[19] = 10;
  std::memcpy(p.data() + 20, body.data(), body.size());
  return p;
}

std::vector<unsigned char> udp(unsigned dst_port, std::size_t payload_size, unsigned char fill) {
  std::vector<unsigned char> u(8 + payload_size, fill);
  put16(u, 0, 4000), put16(u, 2, dst_port), put16(u, 4, static_cast<unsigned>(u.size())), put16(u, 6, 0);
  for (std::size_t i = 0; i < payload_size; ++i) u[8 + i] = static_cast<unsigned char>(fill + i);
  return u;
}

std::vector<unsigned char> ethernet(const std::vector<unsigned char>& ip, bool vlan = false) {
  std::vector<unsigned char> f(vlan ? 18 : 14);
  if (vlan) {
    put16(f, 12, 0x8100), put16(f, 14, 7), put16(f, 16, 0x0800);
  } else {
    put16(f, 12, 0x0800);
  }
  f.insert(f.end(), ip.begin(), ip.end());
  return f;
}

void write_pcap(const std::string& path, std::uint32_t link, const std::vector<std::vector<unsigned char>>& frames,
                std::size_t snap_cut = 0) {
  std::ofstream f(path, std::ios::binary);
  const std::uint32_t header[6] = {0xa1b2c3d4, 0x00040002, 0, 0, 65535, link};
  f.write(reinterpret_cast<const char*>(header), sizeof header);
  std::uint32_t t = 100;
  for (const auto& fr : frames) {
    const std::uint32_t cap = static_cast<std::uint32_t>(snap_cut ? std::min(snap_cut, fr.size()) : fr.size());
    const std::uint32_t rec[4] = {t++, 5, cap, static_cast<std::uint32_t>(fr.size())};
    f.write(reinterpret_cast<const char*>(rec), sizeof rec);
    f.write(reinterpret_cast<const char*>(fr.data()), cap);
  }
}

TEST(Pcap, EthernetVlanFragmentsAndFilter) {
  testing::TempDir dir;
  const auto big = udp(7502, 3000, 3);  // fragmented in three, delivered out of order
  const std::vector<unsigned char> a(big.begin(), big.begin() + 1480), b(big.begin() + 1480, big.begin() + 2960),
      c(big.begin() + 2960, big.end());
  write_pcap(dir.file("a.pcap"), 1,
             {ethernet(ipv4(udp(2368, 1206, 1), 1, 0, false)), ethernet(ipv4(c, 9, 2960, false)),
              ethernet(ipv4(a, 9, 0, true), true), ethernet(ipv4(udp(9999, 10, 0), 2, 0, false)),
              ethernet(ipv4(b, 9, 1480, true)), ethernet(ipv4(udp(2368, 4, 0), 3, 0, false, 6))});
  io::PcapReader r(dir.file("a.pcap"));
  r.set_port_filter({2368, 7502});
  io::UdpDatagram d;
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.dst_port, 2368);
  EXPECT_EQ(d.payload.size(), 1206u);
  EXPECT_EQ(d.src_ip, 0xC0A801C9u);
  EXPECT_EQ(d.stamp_ns, 100 * 1000000000LL + 5000);  // microsecond capture, read at nanosecond precision
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.dst_port, 7502);
  ASSERT_EQ(d.payload.size(), 3000u);
  for (std::size_t i = 0; i < 3000; ++i) ASSERT_EQ(std::to_integer<unsigned char>(d.payload[i]), static_cast<unsigned char>(3 + i));
  EXPECT_FALSE(r.next(d));
  EXPECT_EQ(r.stats().frames, 6u);
  EXPECT_EQ(r.stats().datagrams, 2u);
  EXPECT_EQ(r.stats().fragments, 3u);
  EXPECT_EQ(r.stats().filtered, 1u);
  EXPECT_EQ(r.stats().not_udp, 1u);
}

TEST(Pcap, LinuxCookedAndMalformedFrames) {
  testing::TempDir dir;
  auto sll = [](const std::vector<unsigned char>& ip) {
    std::vector<unsigned char> f(16);
    put16(f, 14, 0x0800);
    f.insert(f.end(), ip.begin(), ip.end());
    return f;
  };
  auto lying = ipv4(udp(2368, 100, 0), 4, 0, false);
  put16(lying, 2, 5000);  // total length beyond the frame
  auto short_udp = ipv4(udp(2368, 100, 0), 5, 0, false);
  put16(short_udp, 24, 4000);  // UDP length beyond the datagram
  write_pcap(dir.file("b.pcap"), 113,
             {sll(ipv4(udp(2368, 50, 0), 1, 0, false)), sll(lying), sll(short_udp), {0x00, 0x01}, sll({0x45})});
  io::PcapReader r(dir.file("b.pcap"));
  io::UdpDatagram d;
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.payload.size(), 50u);
  EXPECT_FALSE(r.next(d));
  EXPECT_EQ(r.stats().malformed, 4u);
  // A capture whose frames were cut by the snap length is counted, never read past.
  write_pcap(dir.file("c.pcap"), 1, {ethernet(ipv4(udp(2368, 1206, 0), 1, 0, false))}, 200);
  io::PcapReader cut(dir.file("c.pcap"));
  EXPECT_FALSE(cut.next(d));
  EXPECT_EQ(cut.stats().malformed, 1u);
}

TEST(Pcap, ErrorsNameTheFile) {
  testing::TempDir dir;
  std::ofstream(dir.file("junk.pcap")) << "not a capture at all";
  try {
    io::PcapReader r(dir.file("junk.pcap"));
    FAIL();
  } catch (const io::PcapError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.pcap"), std::string::npos);
  }
  EXPECT_THROW(io::PcapReader(dir.file("missing.pcap")), io::PcapError);
  // Truncated in the middle of a record.
  write_pcap(dir.file("t.pcap"), 1, {ethernet(ipv4(udp(2368, 100, 0), 1, 0, false))});
  std::filesystem::resize_file(dir.file("t.pcap"), std::filesystem::file_size(dir.file("t.pcap")) - 20);
  io::PcapReader t(dir.file("t.pcap"));
  io::UdpDatagram d;
  EXPECT_THROW(t.next(d), io::PcapError);
}

TEST(Pcap, RealOusterCaptureReassemblesItsFragments) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  io::PcapReader r((data / "ouster/OS-2-128-U1_v2.3.0_1024x10.pcap").string());
  r.set_port_filter({7502});
  io::UdpDatagram d;
  std::size_t n = 0;
  while (r.next(d)) {
    EXPECT_EQ(d.payload.size(), 24832u);
    ++n;
  }
  EXPECT_EQ(n, 64u);  // SOURCES.md: one frame of 64 lidar packets
}

// What PcapWriter writes, PcapReader reads back: payloads, ports, addresses, nanosecond stamps, and
// datagrams larger than a frame fragmented and reassembled.
TEST(PcapWriter, RoundTripWithFragments) {
  testing::TempDir dir;
  std::vector<std::vector<std::byte>> sent;
  for (std::size_t size : {100u, 1206u, 1472u, 1473u, 24832u}) {
    std::vector<std::byte> p(size);
    for (std::size_t k = 0; k < size; ++k) p[k] = static_cast<std::byte>((k * 7 + size) & 0xFF);
    sent.push_back(std::move(p));
  }
  {
    io::PcapWriter w(dir.file("w.pcap"));
    for (std::size_t i = 0; i < sent.size(); ++i)
      w.write(1'700'000'000'000'000'123 + static_cast<std::int64_t>(i), 0xC0A801C9, 2368, 0xFFFFFFFF,
              static_cast<std::uint16_t>(2368 + i), sent[i]);
    EXPECT_EQ(w.frames(), 1u + 1u + 1u + 2u + 17u);  // 24,840 UDP bytes in 1,480-byte fragments
  }
  io::PcapReader r(dir.file("w.pcap"));
  io::UdpDatagram d;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    ASSERT_TRUE(r.next(d)) << i;
    EXPECT_EQ(d.stamp_ns, 1'700'000'000'000'000'123 + static_cast<std::int64_t>(i));
    EXPECT_EQ(d.src_ip, 0xC0A801C9u);
    EXPECT_EQ(d.dst_port, 2368 + i);
    ASSERT_EQ(d.payload.size(), sent[i].size());
    EXPECT_TRUE(std::equal(d.payload.begin(), d.payload.end(), sent[i].begin()));
  }
  EXPECT_FALSE(r.next(d));
  EXPECT_EQ(r.stats().malformed, 0u);
  EXPECT_EQ(r.stats().fragments, 19u);
}

}  // namespace
}  // namespace ndtloc
