// Decoded points -> complete rotations, cut where the azimuth passes a configurable angle.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "ndtloc/drivers/lidar_point.hpp"

namespace ndtloc::drivers {

struct Scan {
  std::vector<LidarPoint> points;  // firing order
  double start = 0, end = 0;       // first and last firing, seconds
  bool partial = false;            // not a whole rotation (the first or last of a stream)
};

class ScanAssembler {
 public:
  // cut_azimuth: degrees where one rotation ends and the next begins (0: where the azimuth wraps).
  explicit ScanAssembler(double cut_azimuth = 0.0) : cut_(cut_azimuth) {}

  // Adds points in firing order; every rotation they complete is appended to `done`. A firing more
  // than 1 ms before the last one or 0.5 s after it ends the rotation so far (partial unless it had
  // reached the cut).
  void add(std::span<const LidarPoint> points, std::vector<Scan>& done);
  // The rotation in progress, if any (flagged partial unless it reached the cut), ending the stream.
  std::optional<Scan> flush();

 private:
  double relative(float azimuth) const;
  void close(std::vector<Scan>& done, bool complete);

  double cut_;
  Scan current_;
  double last_relative_ = -1;
  bool armed_ = true;
  bool first_ = true;
};

}  // namespace ndtloc::drivers
