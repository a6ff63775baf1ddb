#include "ndtloc/transport/laser_scan.hpp"

#include <cmath>

#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::transport {

LaserScan to_laser_scan(const sensor_msgs::msg::LaserScan& m) {
  LaserScan s;
  s.stamp = static_cast<double>(to_nanoseconds(m.header().stamp())) * 1e-9;
  s.angle_min = m.angle_min();
  s.angle_max = m.angle_max();
  s.angle_increment = m.angle_increment();
  s.time_increment = m.time_increment();
  s.scan_time = m.scan_time();
  s.range_min = m.range_min();
  s.range_max = m.range_max();
  s.ranges = m.ranges();
  s.intensities = m.intensities();
  return s;
}

sensor_msgs::msg::LaserScan to_laser_scan_message(const LaserScan& s, const std::string& frame_id) {
  sensor_msgs::msg::LaserScan m;
  m.header().frame_id(frame_id);
  m.header().stamp(to_time(static_cast<std::int64_t>(std::llround(s.stamp * 1e9))));
  m.angle_min(s.angle_min);
  m.angle_max(s.angle_max);
  m.angle_increment(s.angle_increment);
  m.time_increment(s.time_increment);
  m.scan_time(s.scan_time);
  m.range_min(s.range_min);
  m.range_max(s.range_max);
  m.ranges(s.ranges);
  m.intensities(s.intensities);
  return m;
}

}  // namespace ndtloc::transport
