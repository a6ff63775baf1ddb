#include "ndtloc/core/laser_scan.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ndtloc {

std::string laser_scan_layout_error(const LaserScan& s) {
  auto finite = [](float v) { return std::isfinite(v); };
  if (!finite(s.angle_min) || !finite(s.angle_max) || !finite(s.angle_increment))
    return "angle_min, angle_max or angle_increment is not finite";
  if (!finite(s.time_increment) || !finite(s.scan_time)) return "time_increment or scan_time is not finite";
  if (!finite(s.range_min) || !finite(s.range_max) || s.range_min < 0 || !(s.range_max > s.range_min))
    return "range_min " + std::to_string(s.range_min) + " and range_max " + std::to_string(s.range_max) +
           " are not limits (0 <= range_min < range_max)";
  if (s.ranges.empty()) return "no ranges";
  const double span = static_cast<double>(s.angle_max) - s.angle_min;
  if (s.ranges.size() == 1) {
    if (span != 0 && s.angle_increment == 0) return "angle_increment is 0";
  } else {
    if (s.angle_increment == 0) return "angle_increment is 0";
    if (span == 0 || (span > 0) != (s.angle_increment > 0))
      return "angle_increment " + std::to_string(s.angle_increment) + " runs against angle_max - angle_min " +
             std::to_string(span);
    // The beams' count from the angles; drivers compute angle_max in float, so up to half a beam off.
    const double beams = span / s.angle_increment + 1;
    if (std::abs(beams - static_cast<double>(s.ranges.size())) >= 0.5) {
      char given[32];
      std::snprintf(given, sizeof given, "%.1f", beams);
      return std::to_string(s.ranges.size()) + " ranges where the angles give " + given +
             " beams ((angle_max - angle_min) / angle_increment + 1)";
    }
  }
  if (!s.intensities.empty() && s.intensities.size() != s.ranges.size())
    return std::to_string(s.intensities.size()) + " intensities for " + std::to_string(s.ranges.size()) + " ranges";
  return "";
}

LaserScanCounts laser_scan_points(const LaserScan& s, std::vector<Eigen::Vector2f>& points, std::vector<float>* dt) {
  if (const std::string why = laser_scan_layout_error(s); !why.empty())
    throw std::invalid_argument("LaserScan: " + why);
  points.clear();
  if (dt) dt->clear();
  LaserScanCounts c;
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const float r = s.ranges[i];
    if (!std::isfinite(r)) {
      ++c.non_finite;
      continue;
    }
    if (r < s.range_min || r > s.range_max) {
      ++c.out_of_range;
      continue;
    }
    // In double: at 2,000 beams the float sum of increments drifts by a beam's width.
    const double a = s.angle_min + static_cast<double>(i) * s.angle_increment;
    points.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)));
    if (dt) dt->push_back(static_cast<float>(static_cast<double>(i) * s.time_increment));
    ++c.points;
  }
  return c;
}

}  // namespace ndtloc
