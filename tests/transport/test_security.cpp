// DDS Security from an sros2-style enclave (certificates made by the test with openssl): secured
// participants authenticate and exchange data; an unsecured reader is never matched with a secured
// writer, and learns nothing; the loopback traffic of a secured pair never shows its data or its
// topic in the clear.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "dds_test_support.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;
using transport::Qos;

transport::ParticipantOptions secured(const std::string& node, const std::string& enclave) {
  transport::ParticipantOptions o = testing::loopback(node);
  o.security_enclave = enclave;
  return o;
}

// An sros2-style enclave for the node ndtloc_test in `directory` (tests/transport/make_enclave.sh).
::testing::AssertionResult make_enclave(const std::string& directory) {
  const auto made = testing::run_command(std::string(NDTLOC_SOURCE_DIR) + "/tests/transport/make_enclave.sh " +
                                         directory + " ndtloc_test");
  if (made.status == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "make_enclave.sh: " << made.out;
}

TEST(DdsSecurity, SecuredParticipantsTalkAndAnUnsecuredReaderIsShutOut) {
  testing::TempDir dir;
  const std::string enclave = dir.file("enclave");
  ASSERT_TRUE(make_enclave(enclave));

  transport::Participant writer_side(secured("secure_writer", enclave));
  transport::Participant reader_side(secured("secure_reader", enclave));
  transport::Participant outsider(secured("outsider", ""));  // security off

  std::atomic<int> secured_got{0}, outsider_got{0};
  auto secure_reader = reader_side.reader<std_msgs::msg::String>(
      "/status", Qos::system_default(), [&](const std_msgs::msg::String& m, const auto&) {
        if (m.data() == "secret") ++secured_got;
      });
  auto plain_reader = outsider.reader<std_msgs::msg::String>(
      "/status", Qos::system_default(), [&](const std_msgs::msg::String&, const auto&) { ++outsider_got; });
  auto writer = writer_side.writer<std_msgs::msg::String>("/status", Qos::system_default());
  ASSERT_TRUE(writer.wait_for_readers(1, 20s)) << "the secured reader never matched";
  std_msgs::msg::String m;
  m.data("secret");
  for (int i = 0; i < 30 && secured_got == 0; ++i) {
    writer.write(m);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_GT(secured_got.load(), 0);
  for (int i = 0; i < 10; ++i) {  // a second more of writing, for the outsider to have had its chance
    writer.write(m);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(writer.matched(), 1u);  // the secured reader only
  EXPECT_EQ(plain_reader.matched(), 0u);
  EXPECT_EQ(outsider_got.load(), 0);
}

// Every frame on the loopback interface while it lives (an AF_PACKET socket: needs CAP_NET_RAW).
class LoopbackCapture {
 public:
  LoopbackCapture() {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_protocol = htons(ETH_P_ALL);
    where.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&where), sizeof where) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    thread_ = std::thread([this] {
      std::vector<char> frame(1 << 16);
      while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) continue;
        const ssize_t n = ::recv(fd_, frame.data(), frame.size(), 0);
        std::lock_guard lock(mutex_);
        if (n > 0) frames_.emplace_back(frame.data(), static_cast<std::size_t>(n));
      }
    });
  }
  ~LoopbackCapture() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  bool capturing() const { return fd_ >= 0; }
  // Frames seen so far, and how many of them hold `text`.
  std::pair<std::size_t, std::size_t> frames_with(const std::string& text) {
    std::lock_guard lock(mutex_);
    const auto holds = [&](const std::string& f) { return f.find(text) != std::string::npos; };
    return {frames_.size(), static_cast<std::size_t>(std::count_if(frames_.begin(), frames_.end(), holds))};
  }

 private:
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<std::string> frames_;
  std::thread thread_;
};

// A pair exchanging `marker` on `topic` over UDP on loopback for `seconds`, captured on the wire:
// how many samples arrived, and the capture's frames (all, with the marker, with the topic).
struct WireResult {
  int received = 0;
  std::size_t frames = 0, with_marker = 0, with_topic = 0;
};
WireResult exchange_on_the_wire(const std::string& enclave, const std::string& topic, const std::string& marker) {
  LoopbackCapture capture;
  if (!capture.capturing()) return {-1};
  auto options = [&](const std::string& node) {
    transport::ParticipantOptions o = secured(node, enclave);
    o.transport = transport::TransportMode::Udp;  // shared memory would not pass the interface
    return o;
  };
  transport::Participant writer_side(options("wire_writer")), reader_side(options("wire_reader"));
  std::atomic<int> got{0};
  auto reader = reader_side.reader<std_msgs::msg::String>("/" + topic, Qos::system_default(),
                                                          [&](const std_msgs::msg::String& m, const auto&) {
                                                            if (m.data().find(marker) != std::string::npos) ++got;
                                                          });
  auto writer = writer_side.writer<std_msgs::msg::String>("/" + topic, Qos::system_default());
  if (!writer.wait_for_readers(1, 20s)) return {};
  std_msgs::msg::String m;
  m.data("the day's secret: " + marker);
  for (int i = 0; i < 20; ++i) {
    writer.write(m);
    std::this_thread::sleep_for(50ms);
  }
  std::this_thread::sleep_for(200ms);
  WireResult r;
  r.received = got;
  std::tie(r.frames, r.with_marker) = capture.frames_with(marker);
  r.with_topic = capture.frames_with(topic).second;
  return r;
}

// The proof: with the enclave's governance (data ENCRYPT, discovery ENCRYPT) the payload
// and the topic name never cross the interface in the clear. The same exchange unsecured shows
// both, so the capture did see the traffic.
TEST(DdsSecurity, NoPlaintextOfTheDataOrTopicOnTheWire) {
  testing::TempDir dir;
  const std::string enclave = dir.file("enclave");
  ASSERT_TRUE(make_enclave(enclave));
  const WireResult plain = exchange_on_the_wire("", "ndtloc_wire_topic_plain", "NDTLOC-MARKER-PLAIN-5f3a9c");
  if (plain.received < 0) GTEST_SKIP() << "no CAP_NET_RAW: the loopback interface cannot be captured here";
  EXPECT_GT(plain.received, 0);
  EXPECT_GT(plain.with_marker, 0u) << "the capture saw " << plain.frames << " frames, none with the plain marker";
  EXPECT_GT(plain.with_topic, 0u);

  const WireResult secure = exchange_on_the_wire(enclave, "ndtloc_wire_topic_secret", "NDTLOC-MARKER-SECRET-8e1d47");
  EXPECT_GT(secure.received, 0) << "the secured pair exchanged nothing";
  EXPECT_GT(secure.frames, 20u);
  EXPECT_EQ(secure.with_marker, 0u) << "the secured data crossed loopback in the clear";
  EXPECT_EQ(secure.with_topic, 0u) << "the secured topic's name crossed loopback in the clear";
  std::printf("loopback frames: unsecured %zu (%zu with the marker, %zu with the topic), secured %zu (%zu, %zu); "
              "samples received %d and %d\n",
              plain.frames, plain.with_marker, plain.with_topic, secure.frames, secure.with_marker, secure.with_topic,
              plain.received, secure.received);
}

TEST(DdsSecurity, ABrokenEnclaveIsRefusedWithTheReason) {
  testing::TempDir dir;
  const std::string enclave = dir.file("enclave");
  ASSERT_TRUE(make_enclave(enclave));
  std::filesystem::remove(enclave + "/permissions.p7s");
  try {
    transport::Participant p(secured("broken", enclave));
    ADD_FAILURE() << "an enclave without permissions must not make a participant";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("permissions.p7s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ndtloc
