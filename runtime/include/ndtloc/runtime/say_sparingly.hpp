// A trouble that may repeat for every scan is said at its 1st, 10th, 100th ... time, so that a
// daemon's log says it and its count without filling the disk.
#pragma once

#include <cstdint>

namespace ndtloc::runtime {

constexpr bool worth_saying(std::uint64_t count) {
  if (count == 0) return false;
  while (count % 10 == 0) count /= 10;
  return count == 1;
}

}  // namespace ndtloc::runtime
