#include "ndtloc/drivers/scan_assembler.hpp"

#include <cmath>

namespace ndtloc::drivers {
namespace {
constexpr double kEdge = 5.0;  // degrees from the cut within which a scan counts as starting or ending there
// A firing this much earlier than the last (the clock went back: a capture looped, a sensor's clock
// stepped) or later (the packets stopped) cannot be of the same rotation: the rotation so far ends
// there (partial unless it had reached the cut) and a new one starts.
constexpr double kBackwards = 1e-3, kGap = 0.5;  // seconds
}

double ScanAssembler::relative(float azimuth) const { return std::fmod(azimuth - cut_ + 720.0, 360.0); }

void ScanAssembler::close(std::vector<Scan>& done, bool complete) {
  if (current_.points.empty()) return;
  const double first = relative(current_.points.front().azimuth);
  current_.partial = !complete || (first_ && first > kEdge);
  done.push_back(std::move(current_));
  current_ = Scan{};
  first_ = false;
}

void ScanAssembler::add(std::span<const LidarPoint> points, std::vector<Scan>& done) {
  for (const LidarPoint& p : points) {
    const double rel = relative(p.azimuth);
    if (!current_.points.empty() && (p.stamp < current_.end - kBackwards || p.stamp > current_.end + kGap)) {
      close(done, last_relative_ > 360.0 - kEdge);  // whole if it had reached the cut
      first_ = true;  // the next is a stream's first: whole only if it starts at the cut
      last_relative_ = -1;
      armed_ = true;
    }
    // Passing the cut: the relative azimuth falls from near 360 back to near 0. Interpolated azimuths
    // jitter around the cut, so a new cut is armed only once the rotation is well under way.
    if (rel > 90.0 && rel < 270.0) armed_ = true;
    if (armed_ && last_relative_ >= 0 && last_relative_ - rel > 180.0) {
      close(done, true);
      armed_ = false;
    }
    if (current_.points.empty()) current_.start = p.stamp;
    current_.end = p.stamp;
    current_.points.push_back(p);
    last_relative_ = rel;
  }
}

std::optional<Scan> ScanAssembler::flush() {
  if (current_.points.empty()) return std::nullopt;
  std::vector<Scan> done;
  close(done, last_relative_ > 360.0 - kEdge);
  last_relative_ = -1;
  armed_ = true;
  return std::move(done.front());
}

}  // namespace ndtloc::drivers
