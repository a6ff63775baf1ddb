// What a long-running process says about troubles that repeat: their 1st, 10th, 100th ... time, and
// a new one at once, with the count so far.
#include <gtest/gtest.h>

#include <string>

#include "ndtloc/runtime/say_sparingly.hpp"

namespace ndtloc {
namespace {

int lines(const std::string& text) {
  int n = 0;
  for (const char c : text) n += c == '\n';
  return n;
}

TEST(SaySparingly, PowersOfTenAreWorthSaying) {
  for (const std::uint64_t n : {1, 10, 100, 1000, 1000000}) EXPECT_TRUE(runtime::worth_saying(n)) << n;
  for (const std::uint64_t n : {0, 2, 9, 11, 20, 101, 110}) EXPECT_FALSE(runtime::worth_saying(n)) << n;
}

TEST(ScanFailures, CountsEveryFailureAndSaysANewErrorOrARoundCount) {
  runtime::ScanFailures failures("node");
  testing::internal::CaptureStderr();
  for (int k = 0; k < 12; ++k) failures.record(1.0 + k, "the disk is full");
  const std::string repeated = testing::internal::GetCapturedStderr();
  EXPECT_EQ(failures.count(), 12u);
  EXPECT_EQ(lines(repeated), 2) << repeated;  // the 1st and the 10th
  EXPECT_NE(repeated.find("node: a scan at 1.000 failed: the disk is full (1 failed so far)"), std::string::npos) << repeated;
  EXPECT_NE(repeated.find("(10 failed so far)"), std::string::npos) << repeated;

  testing::internal::CaptureStderr();
  failures.record(13.0, "no route to host");  // new: said at once
  failures.record(14.0, "no route to host");  // the 14th, same error: not
  const std::string changed = testing::internal::GetCapturedStderr();
  EXPECT_EQ(failures.count(), 14u);
  EXPECT_EQ(lines(changed), 1) << changed;
  EXPECT_NE(changed.find("at 13.000 failed: no route to host (13 failed so far)"), std::string::npos) << changed;
}

}  // namespace
}  // namespace ndtloc
