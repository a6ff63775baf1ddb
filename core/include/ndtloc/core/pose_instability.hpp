// The estimate against dead reckoning, as Autoware's pose_instability_detector compares them: from
// the estimate `window` seconds ago, the wheels' measured motion since is integrated, and where it
// lands is compared with the estimate now in along-track, across-track and heading. Instead of fixed
// tolerances the difference is judged by its own uncertainty - both estimates' covariances and the
// dead reckoning's, from the same motion noise the localizer predicts with (MotionNoise: the
// odometry's drift per metre, its heading drift per second, what it misses besides) - as a 3-DoF
// chi-square statistic. A jump the odometry did not make (a map moved under the car, a match gone
// astray), or an estimate that drifts sideways while the wheels go straight (the sensor turned in its
// mount), stands out against it.
#pragma once

#include <array>
#include <cstddef>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/deskew.hpp"
#include "ndtloc/core/prediction_uncertainty.hpp"

namespace ndtloc {

struct InstabilityOptions {
  double window = 1.0;  // seconds of dead reckoning an estimate is compared over
};

struct InstabilityCheck {
  double chi_square = 0;  // of (along, across, heading): 3 degrees of freedom
  double along = 0, across = 0, heading = 0;  // the estimate minus the dead reckoning (m, m, rad)
  double span = 0;        // seconds dead-reckoned
};

class PoseInstabilityMonitor {
 public:
  explicit PoseInstabilityMonitor(InstabilityOptions options = {}, MotionNoise noise = {})
      : options_(options), noise_(noise) {}

  // One reported pose with its covariance (x, y, z, rotations), whether it was a good match, and the
  // wheels' body twist since the previous pose (nullopt: none measured - the window starts again).
  // A check once a good pose at least `window` old is held; constant memory (a ring of poses).
  std::optional<InstabilityCheck> add(double stamp, const Eigen::Isometry3d& pose,
                                      const Eigen::Matrix<double, 6, 6>& covariance, bool good,
                                      const std::optional<Twist>& wheels);
  // Forget the poses (a pose given from outside, the clock gone back).
  void reset() { size_ = 0; }

 private:
  struct Entry {
    double stamp = 0;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // x, y, heading
    bool good = false;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();  // dead-reckoned from the entry before
    double distance = 0;
  };
  static constexpr std::size_t kCapacity = 256;  // poses: a 1 s window at 255 Hz; faster, merged
  Entry& at(std::size_t i) { return ring_[(first_ + i) % kCapacity]; }

  InstabilityOptions options_;
  MotionNoise noise_;
  std::array<Entry, kCapacity> ring_{};
  std::size_t first_ = 0, size_ = 0;
};

}  // namespace ndtloc
