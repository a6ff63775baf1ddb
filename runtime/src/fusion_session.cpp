#include "ndtloc/runtime/fusion_session.hpp"

#include <algorithm>

#include "ndtloc/core/stamp.hpp"

namespace ndtloc::runtime {
namespace {

template <int N> Eigen::Matrix<double, N, N> matrix_of(const std::array<double, N * N>& a) {
  return Eigen::Map<const Eigen::Matrix<double, N, N, Eigen::RowMajor>>(a.data());
}

}  // namespace

fusion::PoseReading to_reading(const io::msg::Header& h, const io::msg::PoseWithCovariance& p) {
  fusion::PoseReading r;
  r.stamp = from_ns(h.stamp_ns);
  r.position = p.position;
  r.orientation = p.orientation;
  r.covariance = matrix_of<6>(p.covariance);
  return r;
}

fusion::TwistReading to_reading(const io::msg::Header& h, const io::msg::TwistWithCovariance& t) {
  fusion::TwistReading r;
  r.stamp = from_ns(h.stamp_ns);
  r.linear = t.linear;
  r.angular = t.angular;
  r.covariance = matrix_of<6>(t.covariance);
  return r;
}

fusion::ImuReading to_reading(const io::msg::Imu& m) {
  fusion::ImuReading r;
  r.stamp = from_ns(m.header.stamp_ns);
  r.orientation = m.orientation;
  r.orientation_covariance = matrix_of<3>(m.orientation_covariance);
  r.angular_velocity = m.angular_velocity;
  r.angular_velocity_covariance = matrix_of<3>(m.angular_velocity_covariance);
  r.linear_acceleration = m.linear_acceleration;
  r.linear_acceleration_covariance = matrix_of<3>(m.linear_acceleration_covariance);
  return r;
}

Eigen::Isometry3d FusionOutput::world_from_base() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = state.x.segment<3>(fusion::kX);
  t.linear() = fusion::from_rpy(state.x(fusion::kRoll), state.x(fusion::kPitch), state.x(fusion::kYaw));
  return t;
}

std::string tf_frame(const std::string& frame, const std::string& fallback) {
  if (frame.empty()) return fallback;
  return frame.front() == '/' ? frame.substr(1) : frame;
}

TransformLookup lookup_in(const TransformBuffer& tf) {
  return [&tf](const std::string& target, const std::string& source, double stamp) {
    return tf.lookup(target, source, stamp);
  };
}

FusionSession::FusionSession(FusionConfig config, TransformLookup lookup)
    : config_(std::move(config)),
      tf_(std::move(lookup)),
      estimator_(config_.estimator, static_cast<int>(config_.inputs.size())),
      memory_(config_.inputs.size()),
      refusals_(config_.inputs.size()) {}

int FusionSession::input_of(const std::string& topic) const {
  for (std::size_t i = 0; i < config_.inputs.size(); ++i)
    if (config_.inputs[i].topic == topic) return static_cast<int>(i);
  return -1;
}

std::optional<Eigen::Isometry3d> FusionSession::lookup(const std::string& target, const std::string& source,
                                                       double stamp) const {
  if (target == source) return Eigen::Isometry3d::Identity();
  return tf_(target, source, stamp + config_.transform_time_offset);
}

void FusionSession::submit(const fusion::PreparedInput& p, int input) {
  InputRefusals& r = refusals_[static_cast<std::size_t>(input)];
  switch (p.status) {
    case fusion::InputStatus::Ok: estimator_.enqueue(p.measurement); break;
    case fusion::InputStatus::NotFinite: ++r.not_finite; break;
    case fusion::InputStatus::BadCovariance: ++r.bad_covariance; break;
    case fusion::InputStatus::NoTransform: ++r.no_transform; break;
    case fusion::InputStatus::NotSelected:
    case fusion::InputStatus::FirstDifferential: break;
  }
}

template <class Prepare>
void FusionSession::through(int input, const std::string& target, const std::string& frame, double stamp,
                            Prepare&& prepare) {
  if (const auto t = lookup(target, tf_frame(frame, target), stamp))
    submit(prepare(*t), input);
  else
    submit({fusion::InputStatus::NoTransform, {}}, input);
}

bool FusionSession::add(int input, const io::msg::Odometry& m) {
  const FusionInput& in = config_.inputs.at(static_cast<std::size_t>(input));
  if (in.kind != FusionInputKind::Odometry) return false;
  const double stamp = from_ns(m.header.stamp_ns);
  const fusion::StateVector& x = estimator_.state().x;
  // The pose part in its header frame, the twist part in the child frame (nav_msgs/Odometry's
  // contract); a part the config selects nothing of is not looked at (robot_localization's split).
  const auto& mask = in.config.mask;
  const auto any = [&](int from) { return std::any_of(mask.begin() + from, mask.begin() + from + 6, [](bool b) { return b; }); };
  if (any(0))
    through(input, config_.world_frame, m.header.frame_id, stamp, [&](const Eigen::Isometry3d& t) {
      return fusion::prepare_pose(to_reading(m.header, m.pose), t, in.config, memory_[input], x);
    });
  if (any(6))
    through(input, config_.base_link_frame, m.child_frame_id, stamp, [&](const Eigen::Isometry3d& t) {
      return fusion::prepare_twist(to_reading(m.header, m.twist), t, in.config, x);
    });
  return true;
}

bool FusionSession::add(int input, const io::msg::Imu& m) {
  const FusionInput& in = config_.inputs.at(static_cast<std::size_t>(input));
  if (in.kind != FusionInputKind::Imu) return false;
  const auto t = lookup(config_.base_link_frame, tf_frame(m.header.frame_id, config_.base_link_frame),
                        from_ns(m.header.stamp_ns));
  if (!t) {
    submit({fusion::InputStatus::NoTransform, {}}, input);
    return true;
  }
  const fusion::PreparedImu p = fusion::prepare_imu(to_reading(m), *t, in.config, memory_[input], estimator_.state().x);
  submit(p.orientation, input);
  submit(p.rates, input);
  submit(p.acceleration, input);
  return true;
}

bool FusionSession::add(int input, const io::msg::PoseWithCovarianceStamped& m) {
  const FusionInput& in = config_.inputs.at(static_cast<std::size_t>(input));
  if (in.kind != FusionInputKind::Pose) return false;
  through(input, config_.world_frame, m.header.frame_id, from_ns(m.header.stamp_ns), [&](const Eigen::Isometry3d& t) {
    return fusion::prepare_pose(to_reading(m.header, m.pose), t, in.config, memory_[input], estimator_.state().x);
  });
  return true;
}

bool FusionSession::add(int input, const io::msg::TwistWithCovarianceStamped& m) {
  const FusionInput& in = config_.inputs.at(static_cast<std::size_t>(input));
  if (in.kind != FusionInputKind::Twist) return false;
  through(input, config_.base_link_frame, m.header.frame_id, from_ns(m.header.stamp_ns),
          [&](const Eigen::Isometry3d& t) {
            return fusion::prepare_twist(to_reading(m.header, m.twist), t, in.config, estimator_.state().x);
          });
  return true;
}

void FusionSession::set_pose(const io::msg::PoseWithCovarianceStamped& m) {
  fusion::FilterState s;
  s.stamp = from_ns(m.header.stamp_ns);
  s.x.segment<3>(fusion::kX) = m.pose.position;
  s.x.segment<3>(fusion::kRoll) = fusion::to_rpy(m.pose.orientation.normalized().toRotationMatrix());
  s.P = config_.estimator.initial_covariance;
  s.P.topLeftCorner<6, 6>() = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(m.pose.covariance.data());
  estimator_.set_state(s);
}

bool FusionSession::update(double now) {
  estimator_.integrate(now);
  return estimator_.initialized();
}

std::optional<FusionOutput> FusionSession::tick(double now) {
  update(now);
  auto out = output();
  if (!out || out->state.stamp <= last_tick_stamp_) return std::nullopt;
  last_tick_stamp_ = out->state.stamp;
  return out;
}

std::optional<FusionOutput> FusionSession::output() const {
  if (!estimator_.initialized()) return std::nullopt;
  FusionOutput out;
  out.state = estimator_.state();
  if (config_.is_map_instance()) {
    // At the estimate's stamp, else the latest there is (robot_localization's lookupTransformSafe:
    // the odom instance's newest transform may be a moment older than this estimate).
    auto odom_from_base = tf_(config_.odom_frame, config_.base_link_frame, out.state.stamp);
    if (!odom_from_base) odom_from_base = tf_(config_.odom_frame, config_.base_link_frame, 0);
    if (odom_from_base) out.map_from_odom = out.world_from_base() * odom_from_base->inverse();
  }
  return out;
}

}  // namespace ndtloc::runtime
