#include "ndtloc/runtime/localization_publisher.hpp"

#include <cstdio>

#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace ndtloc::runtime {

LocalizationPublisher::LocalizationPublisher(transport::Participant& p, std::string map_frame, std::string base_frame,
                                             std::string status_name, std::string hardware_id, std::string odom_frame)
    : map_frame_(std::move(map_frame)),
      base_frame_(std::move(base_frame)),
      status_name_(std::move(status_name)),
      hardware_id_(std::move(hardware_id)),
      odom_frame_(std::move(odom_frame)),
      pose_(p.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", transport::Qos::system_default())),
      tf_(p.writer<tf2_msgs::msg::TFMessage>("/tf", transport::Qos::tf())),
      matched_(p.writer<sensor_msgs::msg::PointCloud2>("/scan_matched_pointcloud", transport::Qos::sensor_data())),
      status_(p.writer<diagnostic_msgs::msg::DiagnosticArray>("/ndt_status", transport::Qos::system_default())) {}

void LocalizationPublisher::publish(double stamp, const Localization& l, std::span<const Eigen::Vector3f> matched_points,
                                    const std::optional<Eigen::Isometry3d>& odom_from_base) {
  const std::int64_t ns = to_ns(stamp);
  geometry_msgs::msg::PoseWithCovarianceStamped pose;
  pose.header().stamp(transport::to_time(ns));
  pose.header().frame_id(map_frame_);
  pose.pose().pose(transport::to_pose(l.pose));
  pose.pose().covariance(transport::to_covariance(l.covariance));
  pose_.write(pose);
  // TF carries only poses that passed the checks: a consumer of map -> base_link never gets a
  // failed match (the pose topic has it, with its grown covariance, and the status says lost).
  if (l.good && (odom_frame_.empty() || odom_from_base)) {
    tf2_msgs::msg::TFMessage tf;
    if (odom_frame_.empty())
      tf.transforms().push_back(transport::to_transform_stamped(l.pose, ns, map_frame_, base_frame_));
    else  // map <- odom = (map <- base_link) (odom <- base_link)^-1
      tf.transforms().push_back(transport::to_transform_stamped(l.pose * odom_from_base->inverse(), ns, map_frame_, odom_frame_));
    tf_.write(tf);
  }
  if (matched_.matched() > 0) {  // the cloud costs a conversion: only for someone listening
    std_msgs::msg::Header h;
    h.stamp(transport::to_time(ns));
    h.frame_id(map_frame_);
    matched_.write(transport::to_point_cloud2(matched_points, h, l.pose.matrix().cast<float>()));
  }
}

void LocalizationPublisher::publish_status(double stamp, const Localization& l, std::size_t points, double execution_ms,
                                           double latency_ms) {
  diagnostic_msgs::msg::DiagnosticArray a;
  a.header().stamp(transport::to_time(to_ns(stamp)));
  diagnostic_msgs::msg::DiagnosticStatus s;
  s.level(l.good ? 0 : l.state == TrackingState::Lost ? 2 : 1);
  s.name(status_name_);
  s.message(std::string(to_string(l.state)) + (l.reason.empty() ? "" : ": " + std::string(l.reason)) +
            (l.search_wanted ? " (the prediction; searching off the matching path)" : ""));
  s.hardware_id(hardware_id_);
  auto add = [&](const char* key, std::string value) {
    diagnostic_msgs::msg::KeyValue k;
    k.key(key);
    k.value(std::move(value));
    s.values().push_back(std::move(k));
  };
  auto number = [&](const char* key, double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    add(key, buf);
  };
  add("state", std::string(to_string(l.state)));
  number("transform_probability", l.ndt.transform_probability);
  number("nvtl", l.ndt.nvtl);
  number("iterations", l.ndt.iterations);
  number("execution_time_ms", execution_ms);
  number("latency_ms", latency_ms);
  number("points", static_cast<double>(points));
  number("matched_points", static_cast<double>(l.ndt.matched_points));
  number("starts", l.starts);
  a.status().push_back(std::move(s));
  status_.write(a);
}

}  // namespace ndtloc::runtime
