// sensor_msgs/LaserScan <-> core LaserScan (the layout checks and the conversion to points are
// core/laser_scan's).
#pragma once

#include <string>

#include "ndtloc/core/laser_scan.hpp"
#include "sensor_msgs/msg/LaserScan.h"

namespace ndtloc::transport {

// The message's scan, its stamp in seconds. The layout is not checked here (laser_scan_points does).
LaserScan to_laser_scan(const sensor_msgs::msg::LaserScan& message);
// A message of the scan in `frame_id`, stamped with the scan's stamp.
sensor_msgs::msg::LaserScan to_laser_scan_message(const LaserScan& scan, const std::string& frame_id);

}  // namespace ndtloc::transport
