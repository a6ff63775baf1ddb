#include "ndtloc/runtime/fusion_messages.hpp"

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::runtime::detail {
namespace {

io::msg::Header header(const std_msgs::msg::Header& h) { return {transport::to_nanoseconds(h.stamp()), h.frame_id()}; }
Eigen::Vector3d vec(const geometry_msgs::msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Quaterniond quat(const geometry_msgs::msg::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }

io::msg::PoseWithCovariance pose(const geometry_msgs::msg::PoseWithCovariance& p) {
  io::msg::PoseWithCovariance out;
  out.position = {p.pose().position().x(), p.pose().position().y(), p.pose().position().z()};
  out.orientation = quat(p.pose().orientation());
  out.covariance = p.covariance();
  return out;
}
io::msg::TwistWithCovariance twist(const geometry_msgs::msg::TwistWithCovariance& t) {
  io::msg::TwistWithCovariance out;
  out.linear = vec(t.twist().linear());
  out.angular = vec(t.twist().angular());
  out.covariance = t.covariance();
  return out;
}
template <int Offset> std::array<double, 36> block(const fusion::StateMatrix& p) {
  std::array<double, 36> out;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) out[static_cast<std::size_t>(6 * i + j)] = p(Offset + i, Offset + j);
  return out;
}
void set(geometry_msgs::msg::Vector3& v, const Eigen::Vector3d& e) { v.x(e.x()), v.y(e.y()), v.z(e.z()); }

}  // namespace

io::msg::Odometry from_dds(const nav_msgs::msg::Odometry& m) {
  io::msg::Odometry out;
  out.header = header(m.header());
  out.child_frame_id = m.child_frame_id();
  out.pose = pose(m.pose());
  out.twist = twist(m.twist());
  return out;
}

io::msg::Imu from_dds(const sensor_msgs::msg::Imu& m) {
  io::msg::Imu out;
  out.header = header(m.header());
  out.orientation = quat(m.orientation());
  out.orientation_covariance = m.orientation_covariance();
  out.angular_velocity = vec(m.angular_velocity());
  out.angular_velocity_covariance = m.angular_velocity_covariance();
  out.linear_acceleration = vec(m.linear_acceleration());
  out.linear_acceleration_covariance = m.linear_acceleration_covariance();
  return out;
}

io::msg::PoseWithCovarianceStamped from_dds(const geometry_msgs::msg::PoseWithCovarianceStamped& m) {
  return {header(m.header()), pose(m.pose())};
}

io::msg::TwistWithCovarianceStamped from_dds(const geometry_msgs::msg::TwistWithCovarianceStamped& m) {
  return {header(m.header()), twist(m.twist())};
}

io::msg::NavSatFix from_dds(const sensor_msgs::msg::NavSatFix& m) {
  io::msg::NavSatFix out;
  out.header = header(m.header());
  out.status = m.status().status();
  out.service = m.status().service();
  out.latitude = m.latitude(), out.longitude = m.longitude(), out.altitude = m.altitude();
  out.position_covariance = m.position_covariance();
  out.position_covariance_type = m.position_covariance_type();
  return out;
}

void to_dds(const io::msg::Odometry& m, nav_msgs::msg::Odometry& out) {
  out.header().stamp(transport::to_time(m.header.stamp_ns));
  out.header().frame_id(m.header.frame_id);
  out.child_frame_id(m.child_frame_id);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = m.pose.position;
  pose.linear() = m.pose.orientation.normalized().toRotationMatrix();
  out.pose().pose(transport::to_pose(pose));
  out.pose().covariance(m.pose.covariance);
  set(out.twist().twist().linear(), m.twist.linear);
  set(out.twist().twist().angular(), m.twist.angular);
  out.twist().covariance(m.twist.covariance);
}

void to_dds(const io::msg::NavSatFix& m, sensor_msgs::msg::NavSatFix& out) {
  out.header().stamp(transport::to_time(m.header.stamp_ns));
  out.header().frame_id(m.header.frame_id);
  out.status().status(m.status);
  out.status().service(m.service);
  out.latitude(m.latitude), out.longitude(m.longitude), out.altitude(m.altitude);
  out.position_covariance(m.position_covariance);
  out.position_covariance_type(m.position_covariance_type);
}

void to_odometry(const FusionOutput& o, const FusionConfig& c, nav_msgs::msg::Odometry& out) {
  out.header().stamp(transport::to_time(to_ns(o.state.stamp)));
  out.header().frame_id(c.world_frame);
  out.child_frame_id(c.base_link_frame);
  out.pose().pose(transport::to_pose(o.world_from_base()));
  out.pose().covariance(block<fusion::kX>(o.state.P));
  set(out.twist().twist().linear(), o.state.x.segment<3>(fusion::kVx));
  set(out.twist().twist().angular(), o.state.x.segment<3>(fusion::kVroll));
  out.twist().covariance(block<fusion::kVx>(o.state.P));
}

void to_acceleration(const FusionOutput& o, const FusionConfig& c, geometry_msgs::msg::AccelWithCovarianceStamped& out) {
  out.header().stamp(transport::to_time(to_ns(o.state.stamp)));
  out.header().frame_id(c.base_link_frame);
  set(out.accel().accel().linear(), o.state.x.segment<3>(fusion::kAx));
  set(out.accel().accel().angular(), Eigen::Vector3d::Zero());
  std::array<double, 36> cov{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cov[static_cast<std::size_t>(6 * i + j)] = o.state.P(fusion::kAx + i, fusion::kAx + j);
  for (int i = 3; i < 6; ++i) cov[static_cast<std::size_t>(7 * i)] = 1e6;
  out.accel().covariance(cov);
}

}  // namespace ndtloc::runtime::detail
