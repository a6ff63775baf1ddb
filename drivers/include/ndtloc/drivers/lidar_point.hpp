// A decoded LiDAR return in the sensor frame (REP-103: x forward, y left, z up; metres).
#pragma once

#include <cstdint>
#include <vector>

namespace ndtloc::drivers {

struct LidarPoint {
  float x = 0, y = 0, z = 0;
  float intensity = 0;        // Velodyne: calibrated reflectivity 0..255
  float azimuth = 0;          // degrees, the sensor's own (clockwise from its front)
  float distance = 0;         // metres
  std::uint16_t ring = 0;     // laser index ordered by elevation, 0 = lowest
  std::uint16_t channel = 0;  // laser index in packet order
  std::uint8_t return_type = 0;  // see ReturnType
  double stamp = 0;           // firing time, seconds (absolute)
};

// Which echo a point is: the sensor's single return, or which of a dual pair.
enum ReturnType : std::uint8_t { kReturnSingle = 0, kReturnStrongest = 1, kReturnLast = 2, kReturnBoth = 3 };

}  // namespace ndtloc::drivers
