#include "ndtloc/runtime/localization_publisher.hpp"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <limits>

#include "ndtloc/runtime/matcher_session.hpp"
#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace ndtloc::runtime {
namespace {

// The status's values, in this order (Autoware's ndt_scan_matcher names where it has one).
constexpr const char* kStatusKeys[] = {"state",
                                       "transform_probability",
                                       "nvtl",
                                       "iterations",
                                       "execution_time_ms",
                                       "latency_ms",
                                       "points",
                                       "matched_points",
                                       "starts",
                                       "fit",
                                       "oscillation_count",
                                       "sensor_delay_ms",
                                       "skipping_publish_num",
                                       "distance_since_map_update_m",
                                       "error_ellipse_long_m",
                                       "error_ellipse_lateral_m",
                                       "error_ellipse_long_axis_deg",
                                       "instability_chi_square",
                                       "error_ellipse",
                                       "pose_instability"};

}  // namespace

void set_numbers(diagnostic_msgs::msg::DiagnosticStatus& status, std::size_t first, std::span<const double> numbers) {
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    char buf[32];
    const int n = std::snprintf(buf, sizeof buf, "%.6g", numbers[i]);
    status.values()[first + i].value().assign(buf, static_cast<std::size_t>(std::max(n, 0)));
  }
}

LocalizationPublisher::LocalizationPublisher(transport::Participant& p, std::string map_frame, std::string base_frame,
                                             std::string status_name, std::string hardware_id, std::string odom_frame,
                                             bool publish_tf)
    : publish_tf_(publish_tf),
      map_frame_(std::move(map_frame)),
      base_frame_(std::move(base_frame)),
      status_name_(std::move(status_name)),
      hardware_id_(std::move(hardware_id)),
      odom_frame_(std::move(odom_frame)),
      pose_(p.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", transport::Qos::system_default())),
      tf_(p.writer<tf2_msgs::msg::TFMessage>("/tf", transport::Qos::tf())),
      matched_(p.writer<sensor_msgs::msg::PointCloud2>("/scan_matched_pointcloud", transport::Qos::sensor_data())),
      status_(p.writer<diagnostic_msgs::msg::DiagnosticArray>("/ndt_status", transport::Qos::system_default())),
      diagnostics_(p.writer<diagnostic_msgs::msg::DiagnosticArray>("/diagnostics", transport::Qos::system_default())) {
  pose_message_.header().frame_id(map_frame_);
  tf_message_.transforms().resize(1);
  geometry_msgs::msg::TransformStamped& t = tf_message_.transforms()[0];
  t.header().frame_id(map_frame_);
  t.child_frame_id(odom_frame_.empty() ? base_frame_ : odom_frame_);
  cloud_message_.header().frame_id(map_frame_);
  diagnostic_msgs::msg::DiagnosticStatus& s = status_message_.status().emplace_back();
  s.name(status_name_);
  s.hardware_id(hardware_id_);
  for (const char* key : kStatusKeys) s.values().emplace_back().key(key);
}

void LocalizationPublisher::publish(double stamp, const Localization& l, std::span<const Eigen::Vector3f> matched_points,
                                    const std::optional<Eigen::Isometry3d>& odom_from_base) {
  const std::int64_t ns = to_ns(stamp);
  pose_message_.header().stamp(transport::to_time(ns));
  pose_message_.pose().pose(transport::to_pose(l.pose));
  pose_message_.pose().covariance(transport::to_covariance(l.covariance));
  pose_.write(pose_message_);
  // TF carries only poses that passed the checks: a consumer of map -> base_link never gets a
  // failed match (the pose topic has it, with its grown covariance, and the status says lost).
  if (publish_tf_ && l.good && (odom_frame_.empty() || odom_from_base)) {
    geometry_msgs::msg::TransformStamped& t = tf_message_.transforms()[0];
    t.header().stamp(transport::to_time(ns));
    // map <- odom = (map <- base_link) (odom <- base_link)^-1
    t.transform(transport::to_transform(odom_frame_.empty() ? l.pose : l.pose * odom_from_base->inverse()));
    tf_.write(tf_message_);
  }
  if (matched_.matched() > 0) {  // the cloud costs a conversion: only for someone listening
    cloud_message_.header().stamp(transport::to_time(ns));
    transport::to_point_cloud2(matched_points, cloud_message_.header(), l.pose.matrix().cast<float>(), cloud_message_);
    matched_.write(cloud_message_);
  }
}

void LocalizationPublisher::publish_status(const ScanRecord& r, const std::string& message) {
  status_message_.header().stamp(transport::to_time(to_ns(r.stamp)));
  diagnostic_msgs::msg::DiagnosticStatus& s = status_message_.status()[0];
  s.level(static_cast<std::uint8_t>(r.verdict.level));
  s.message(message);
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();  // said as "nan": not measured
  // In kStatusKeys' order after the state; numbers as %.6g (short enough for the strings' own buffers).
  const double numbers[] = {r.transform_probability,
                            r.nvtl,
                            static_cast<double>(r.iterations),
                            r.match_ms,
                            r.latency_ms,
                            static_cast<double>(r.filtered),
                            static_cast<double>(r.matched),
                            static_cast<double>(r.starts),
                            r.fit,
                            static_cast<double>(r.oscillations),
                            r.sensor_delay_ms,
                            static_cast<double>(r.skipped_in_a_row),
                            r.distance_since_map_m.value_or(kNone),
                            r.ellipse.long_radius,
                            r.ellipse.lateral,
                            r.ellipse.long_axis * 180 / M_PI,
                            r.instability ? r.instability->chi_square : kNone};
  static_assert(std::size(numbers) + 3 == std::size(kStatusKeys));
  auto& values = s.values();
  values[0].value().assign(to_string(r.state));
  set_numbers(s, 1, numbers);
  values[std::size(numbers) + 1].value().assign(to_string(r.verdict.ellipse));
  values[std::size(numbers) + 2].value().assign(to_string(r.verdict.instability));
  for (auto* w : {&status_, &diagnostics_}) w->write(status_message_);
}

}  // namespace ndtloc::runtime
