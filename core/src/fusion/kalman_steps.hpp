// What the EKF and UKF corrections share: choosing the measured variables and their covariance.
#pragma once

#include <Eigen/Cholesky>

#include "ndtloc/core/fusion/kalman_filter.hpp"

namespace ndtloc::fusion::detail {

// Up to 15 rows without touching the heap: corrections run at the IMU's rate.
using SubVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kStateSize, 1>;
using SubMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kStateSize, kStateSize>;
using GainMatrix = Eigen::Matrix<double, kStateSize, Eigen::Dynamic, 0, kStateSize, kStateSize>;

struct Selection {
  int index[kStateSize];
  int size = 0;
  SubVector z;
  SubMatrix R;
};

// The selected variables whose value is finite; R's variances made positive and at least 1e-9 (a
// sensor claiming no error at all would make the gain singular), as robot_localization does.
// False when a selected covariance entry is not finite.
bool select(const Measurement& m, Selection& out);

}  // namespace ndtloc::fusion::detail
