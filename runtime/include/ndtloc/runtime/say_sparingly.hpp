// A trouble that may repeat for every scan is said at its 1st, 10th, 100th ... time, so that a
// daemon's log says it and its count without filling the disk.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace ndtloc::runtime {

constexpr bool worth_saying(std::uint64_t count) {
  if (count == 0) return false;
  while (count % 10 == 0) count /= 10;
  return count == 1;
}

// The scans a process failed to handle and went on after (a write that failed, fusion, a caller's
// output): counted, and said when the error differs from the last one said or its count is worth
// saying. The daemon's loop and the nodes' keep it alike.
class ScanFailures {
 public:
  explicit ScanFailures(std::string who) : who_(std::move(who)) {}
  void record(double stamp, std::string_view error) {
    ++count_;
    if (error == said_ && !worth_saying(count_)) return;
    std::fprintf(stderr, "%s: a scan at %.3f failed: %.*s (%llu failed so far)\n", who_.c_str(), stamp,
                 static_cast<int>(error.size()), error.data(), static_cast<unsigned long long>(count_));
    said_ = error;
  }
  std::uint64_t count() const { return count_; }

 private:
  std::string who_, said_;
  std::uint64_t count_ = 0;
};

}  // namespace ndtloc::runtime
