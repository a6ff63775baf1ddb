#include "ndtloc/sim/inertial.hpp"

#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace ndtloc::sim {
namespace {

constexpr double kGravity = 9.80665;

// Pose, velocity, acceleration and body angular velocity at t, by central differences over h.
struct Motion {
  Eigen::Isometry3d pose;
  Eigen::Vector3d velocity, acceleration, angular_velocity;  // world, world, body
};
std::optional<Motion> motion_at(const Trajectory& base, double t, double h) {
  const auto a = pose_at(base, t - h, 1.0), b = pose_at(base, t, 1.0), c = pose_at(base, t + h, 1.0);
  if (!a || !b || !c) return std::nullopt;
  Motion m;
  m.pose = *b;
  m.velocity = (c->translation() - a->translation()) / (2 * h);
  m.acceleration = (c->translation() - 2 * b->translation() + a->translation()) / (h * h);
  // R(t+h) = R(t) exp([w h]): the body rates from the relative rotation, centred.
  const Eigen::AngleAxisd d(a->linear().transpose() * c->linear());
  m.angular_velocity = d.axis() * d.angle() / (2 * h);
  return m;
}

// The differencing step: at least the trajectory's own spacing. Between its poses the trajectory is
// interpolated linearly, and a second difference over less than one spacing reads that straight line
// (zero acceleration) at some stamps and the whole bend at others.
double difference_step(const Trajectory& base, double wanted) {
  const double spacing = (base.poses.back().t - base.poses.front().t) / static_cast<double>(base.poses.size() - 1);
  return std::max(wanted, spacing);
}

}  // namespace

std::vector<ImuSample> simulate_imu(const Trajectory& base, double rate, const ImuNoise& n, std::uint64_t seed) {
  std::vector<ImuSample> out;
  if (base.poses.size() < 2 || rate <= 0) return out;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uniform(-1, 1);
  Eigen::Vector3d gyro_bias(uniform(rng), uniform(rng), uniform(rng)), accel_bias(uniform(rng), uniform(rng), uniform(rng));
  gyro_bias *= n.gyro_bias, accel_bias *= n.accel_bias;
  const double dt = 1.0 / rate, h = difference_step(base, dt);
  for (std::int64_t i = 2;; ++i) {
    const double t = base.poses.front().t + static_cast<double>(i) * dt;
    if (t + 2 * h > base.poses.back().t) break;
    const auto m = motion_at(base, t, h);
    if (!m) continue;
    ImuSample s;
    s.t = t;
    const Eigen::Matrix3d r = m->pose.linear();
    s.angular_velocity = m->angular_velocity + gyro_bias;
    s.linear_acceleration = r.transpose() * (m->acceleration + Eigen::Vector3d(0, 0, kGravity)) + accel_bias;
    for (int k = 0; k < 3; ++k) {
      s.angular_velocity[k] += n.gyro_noise * gauss(rng);
      s.linear_acceleration[k] += n.accel_noise * gauss(rng);
      gyro_bias[k] += n.gyro_bias_walk * std::sqrt(dt) * gauss(rng);
      accel_bias[k] += n.accel_bias_walk * std::sqrt(dt) * gauss(rng);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<OdometrySample> simulate_odometry(const Trajectory& base, double rate, const OdometryNoise& n,
                                              std::uint64_t seed) {
  std::vector<OdometrySample> out;
  if (base.poses.size() < 2 || rate <= 0) return out;
  std::mt19937_64 rng(seed ^ 0x0D0Full);
  std::normal_distribution<double> gauss;
  const double dt = 1.0 / rate, h = difference_step(base, 0.005);
  for (std::int64_t i = 1;; ++i) {
    const double t = base.poses.front().t + static_cast<double>(i) * dt;
    if (t + 2 * h > base.poses.back().t) break;
    const auto m = motion_at(base, t, h);
    if (!m) continue;
    OdometrySample s;
    s.t = t;
    const Eigen::Vector3d forward = m->pose.linear().col(0);
    s.speed = forward.dot(m->velocity) * (1 + n.speed_scale) + n.speed_noise * gauss(rng);
    s.yaw_rate = (m->pose.linear() * m->angular_velocity).z() + n.yaw_rate_noise * gauss(rng);
    out.push_back(s);
  }
  return out;
}

}  // namespace ndtloc::sim
