// DDS Security from an sros2-style enclave (certificates made by the test with openssl): secured
// participants authenticate and exchange data; an unsecured reader is never matched with a secured
// writer, and learns nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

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

TEST(DdsSecurity, SecuredParticipantsTalkAndAnUnsecuredReaderIsShutOut) {
  testing::TempDir dir;
  const std::string enclave = dir.file("enclave");
  const auto made = testing::run_command(std::string(NDTLOC_SOURCE_DIR) + "/tests/transport/make_enclave.sh " +
                                         enclave + " ndtloc_test");
  ASSERT_EQ(made.status, 0) << made.out;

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

TEST(DdsSecurity, ABrokenEnclaveIsRefusedWithTheReason) {
  testing::TempDir dir;
  const std::string enclave = dir.file("enclave");
  ASSERT_EQ(testing::run_command(std::string(NDTLOC_SOURCE_DIR) + "/tests/transport/make_enclave.sh " + enclave +
                                 " ndtloc_test").status,
            0);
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
