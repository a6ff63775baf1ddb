// Stamps as messages and files carry them (integer nanoseconds) and as ndtloc computes with them
// (seconds, double).
#pragma once

#include <cmath>
#include <cstdint>

namespace ndtloc {

// Stamps as messages carry them (integer nanoseconds) and as the pipeline computes with them
// (seconds). The daemon rounds its own stamps through these as a message would, so that the same
// data through the node processes gives the same numbers bit for bit.
inline std::int64_t to_ns(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }
inline double from_ns(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline double as_message_time(double seconds) { return from_ns(to_ns(seconds)); }

}  // namespace ndtloc
