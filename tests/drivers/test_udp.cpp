// Live UDP on loopback: a capture replayed into the receiver arrives whole; a consumer that does not
// keep up makes the receiver drop and count, never block; senders refuse non-loopback addresses.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "ndtloc/drivers/udp.hpp"
#include "ndtloc/io/pcap.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;

TEST(Udp, LoopbackRoundTrip) {
  drivers::UdpReceiverOptions o;
  o.address = "127.0.0.1";
  o.port = 0;
  drivers::UdpReceiver rx(o);
  ASSERT_NE(rx.port(), 0);
  drivers::UdpSender tx("127.0.0.1", rx.port());
  for (int i = 0; i < 100; ++i) {
    std::vector<unsigned char> p(1206, static_cast<unsigned char>(i));
    ASSERT_TRUE(tx.send(p.data(), p.size()));
  }
  drivers::ReceivedDatagram d;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(rx.pop(d, 2000ms)) << i;
    ASSERT_EQ(d.payload.size(), 1206u);
    EXPECT_EQ(std::to_integer<int>(d.payload[0]), i);
    EXPECT_GT(d.stamp_ns, 0);
  }
  EXPECT_FALSE(rx.pop(d, 20ms));
  EXPECT_EQ(rx.stats().received, 100u);
  EXPECT_EQ(rx.stats().dropped, 0u);
}

TEST(Udp, ASlowConsumerMakesTheReceiverDropNotWait) {
  drivers::UdpReceiverOptions o;
  o.address = "127.0.0.1";
  o.port = 0;
  o.queue_packets = 16;
  drivers::UdpReceiver rx(o);
  drivers::UdpSender tx("127.0.0.1", rx.port());
  std::vector<unsigned char> p(512, 1);
  for (int i = 0; i < 200; ++i) tx.send(p.data(), p.size());
  // Give the socket thread time to take everything off the socket.
  for (int k = 0; k < 1000 && rx.stats().received < 200; ++k) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(rx.stats().received, 200u);
  EXPECT_EQ(rx.stats().dropped, 200u - 16u);
  drivers::ReceivedDatagram d;
  std::size_t n = 0;
  while (rx.pop(d, 20ms)) ++n;
  EXPECT_EQ(n, 16u);
}

TEST(Udp, SendersRefuseRealNetworks) {
  EXPECT_THROW(drivers::UdpSender("192.168.1.201", 2368), std::invalid_argument);
  EXPECT_THROW(drivers::UdpSender("10.0.0.1", 2368), std::invalid_argument);
  EXPECT_THROW(drivers::UdpSender("8.8.8.8", 2368), std::invalid_argument);
  EXPECT_NO_THROW(drivers::UdpSender("localhost", 2368));
  drivers::UdpReceiverOptions o;
  o.address = "not-an-address";
  EXPECT_THROW(drivers::UdpReceiver{o}, std::invalid_argument);
}

TEST(Udp, ReplayingACaptureAtTwiceItsSpeed) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  drivers::UdpReceiverOptions o;
  o.address = "127.0.0.1";
  o.port = 0;
  drivers::UdpReceiver rx(o);
  drivers::UdpSender tx("127.0.0.1", rx.port());
  io::PcapReader pcap((data / "velodyne/nebula/vlp32/packets.pcap").string());
  drivers::ReplayClock clock(2.0);
  io::UdpDatagram d;
  std::int64_t first = -1;
  std::size_t sent = 0, early = 0, off_schedule = 0;
  while (pcap.next(d)) {
    clock.wait(d.stamp_ns);
    const auto now = std::chrono::steady_clock::now();
    if (first < 0) first = d.stamp_ns;
    // Paced by the capture's stamps at twice their speed, and never sent before its time. How late a
    // datagram goes out depends on the machine and its load, and is not this test's to judge.
    const auto offset = std::chrono::nanoseconds((d.stamp_ns - first) / 2);
    off_schedule += std::chrono::abs(clock.due(d.stamp_ns) - clock.due(first) - offset) > std::chrono::nanoseconds(1);
    early += now < clock.due(d.stamp_ns);
    sent += tx.send(d.payload.data(), d.payload.size());
  }
  EXPECT_EQ(off_schedule, 0u);
  EXPECT_EQ(early, 0u);
  drivers::ReceivedDatagram r;
  std::size_t got = 0;
  while (rx.pop(r, 200ms)) got += r.payload.size() == 1206;
  EXPECT_EQ(got, sent);
  EXPECT_EQ(sent, 379u);
}

}  // namespace
}  // namespace ndtloc
