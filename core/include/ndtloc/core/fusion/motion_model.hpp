// robot_localization's omnidirectional constant-acceleration process model: the body-frame velocity
// and acceleration move the position through the orientation's rotation, the body rates move roll,
// pitch and yaw through the Euler-rate matrix, the acceleration moves the velocity.
#pragma once

#include "ndtloc/core/fusion/fusion_state.hpp"

namespace ndtloc::fusion {

// x after `dt` seconds (angles wrapped).
StateVector predict_state(const StateVector& x, double dt);

// d predict_state / dx at x, analytic.
StateMatrix motion_jacobian(const StateVector& x, double dt);

// robot_localization's `dynamic_process_noise_covariance`: the pose block of Q scaled by the squared
// magnitude of the body twist, so that a robot at rest does not grow its pose uncertainty.
StateMatrix velocity_scaled_noise(const StateMatrix& q, const StateVector& x);

}  // namespace ndtloc::fusion
