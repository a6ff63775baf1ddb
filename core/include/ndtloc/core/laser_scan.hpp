// A planar LiDAR's scan as sensor_msgs/LaserScan carries it (REP 117): beam i measured at angle
// angle_min + i * angle_increment in the scanner's frame (counter-clockwise from its x axis, z up), at
// time stamp + i * time_increment; ranges in metres, valid between range_min and range_max; +Inf no
// return, -Inf too close, NaN an erroneous reading.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ndtloc {

struct LaserScan {
  double stamp = 0;  // seconds, of the first beam
  float angle_min = 0, angle_max = 0, angle_increment = 0;  // radians
  float time_increment = 0;  // seconds between beams
  float scan_time = 0;       // seconds between scans
  float range_min = 0, range_max = 0;  // metres
  std::vector<float> ranges;
  std::vector<float> intensities;  // empty, or one per range
};

// What became of a scan's readings.
struct LaserScanCounts {
  std::size_t points = 0;        // kept
  std::size_t non_finite = 0;    // NaN or +-Inf: dropped
  std::size_t out_of_range = 0;  // below range_min or above range_max: dropped
};

// Why the scan's layout is malformed, or "" when it is not: angles or limits not finite, an increment
// of 0 or of the wrong sign (angle_max - angle_min and angle_increment must agree; a scanner turning
// clockwise has angle_max < angle_min and a negative increment), a ranges count that is not the
// angles' (angle_max - angle_min) / angle_increment + 1, intensities of another count, range limits
// negative or crossed.
std::string laser_scan_layout_error(const LaserScan& scan);

// The valid readings as points (x, y) in the scanner's frame, appended to `points` (cleared first) in
// beam order, and each one's time after the scan's stamp in `dt` when given. Throws
// std::invalid_argument with laser_scan_layout_error's reason for a malformed scan.
LaserScanCounts laser_scan_points(const LaserScan& scan, std::vector<Eigen::Vector2f>& points,
                                  std::vector<float>* dt = nullptr);

}  // namespace ndtloc
