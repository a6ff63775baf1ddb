#include <chrono>
#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::transport {
namespace {

Eigen::Quaterniond quaternion(const geometry_msgs::msg::Quaternion& q) {
  Eigen::Quaterniond e(q.w(), q.x(), q.y(), q.z());
  const double n = e.norm();
  if (n < 1e-12) return Eigen::Quaterniond::Identity();
  e.coeffs() /= n;
  return e;
}

geometry_msgs::msg::Quaternion quaternion(const Eigen::Quaterniond& e) {
  geometry_msgs::msg::Quaternion q;
  q.x(e.x()), q.y(e.y()), q.z(e.z()), q.w(e.w());
  return q;
}

}  // namespace

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std_msgs::msg::Header header_now(const std::string& frame_id) {
  std_msgs::msg::Header h;
  h.frame_id(frame_id);
  h.stamp(to_time(now_ns()));
  return h;
}

builtin_interfaces::msg::Time to_time(std::int64_t ns) {
  std::int64_t sec = ns / 1'000'000'000, rem = ns % 1'000'000'000;
  if (rem < 0) rem += 1'000'000'000, --sec;
  builtin_interfaces::msg::Time t;
  t.sec(static_cast<std::int32_t>(sec));
  t.nanosec(static_cast<std::uint32_t>(rem));
  return t;
}

std::int64_t to_nanoseconds(const builtin_interfaces::msg::Time& t) {
  return std::int64_t{t.sec()} * 1'000'000'000 + std::int64_t{t.nanosec()};
}

geometry_msgs::msg::Pose to_pose(const Eigen::Isometry3d& pose) {
  geometry_msgs::msg::Pose p;
  const Eigen::Vector3d t = pose.translation();
  p.position().x(t.x()), p.position().y(t.y()), p.position().z(t.z());
  p.orientation(quaternion(Eigen::Quaterniond(pose.linear())));
  return p;
}

geometry_msgs::msg::Transform to_transform(const Eigen::Isometry3d& pose) {
  geometry_msgs::msg::Transform t;
  const Eigen::Vector3d v = pose.translation();
  t.translation().x(v.x()), t.translation().y(v.y()), t.translation().z(v.z());
  t.rotation(quaternion(Eigen::Quaterniond(pose.linear())));
  return t;
}

Eigen::Isometry3d to_isometry(const geometry_msgs::msg::Pose& pose) {
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = quaternion(pose.orientation()).toRotationMatrix();
  e.translation() = Eigen::Vector3d(pose.position().x(), pose.position().y(), pose.position().z());
  return e;
}

Eigen::Isometry3d to_isometry(const geometry_msgs::msg::Transform& transform) {
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = quaternion(transform.rotation()).toRotationMatrix();
  e.translation() = Eigen::Vector3d(transform.translation().x(), transform.translation().y(), transform.translation().z());
  return e;
}

std::array<double, 36> to_covariance(const Eigen::Matrix<double, 6, 6>& c) {
  std::array<double, 36> out{};
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(out.data()) = c;
  return out;
}

Eigen::Matrix<double, 6, 6> to_matrix(const std::array<double, 36>& c) {
  return Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(c.data());
}

geometry_msgs::msg::TransformStamped to_transform_stamped(const Eigen::Isometry3d& parent_from_child,
                                                          std::int64_t stamp_ns, const std::string& parent,
                                                          const std::string& child) {
  geometry_msgs::msg::TransformStamped t;
  t.header().stamp(to_time(stamp_ns));
  t.header().frame_id(parent);
  t.child_frame_id(child);
  t.transform(to_transform(parent_from_child));
  return t;
}

}  // namespace ndtloc::transport
