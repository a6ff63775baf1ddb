// What a scan matcher says of each scan, the daemon's and the ndt_scanmatcher node's alike:
// /localized_pose (always, with the grown covariance when the match was not good), /tf map ->
// base_link (good matches only), /scan_matched_pointcloud (when someone listens) and /ndt_status.
#pragma once

#include <span>
#include <string>

#include <Eigen/Core>

#include "ndtloc/core/localizer.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::pipeline {

class LocalizationPublisher {
 public:
  // `status_name` and `hardware_id` name the DiagnosticStatus.
  LocalizationPublisher(transport::Participant& participant, std::string map_frame, std::string base_frame,
                        std::string status_name, std::string hardware_id = "");

  // The pose, the transform and the matched scan (base_link points, moved into the map).
  void publish(double stamp, const Localization& l, std::span<const Eigen::Vector3f> matched_points);
  // The status: state, transform probability, NVTL, iterations, execution time, latency, points.
  void publish_status(double stamp, const Localization& l, std::size_t points, double execution_ms, double latency_ms);

 private:
  std::string map_frame_, base_frame_, status_name_, hardware_id_;
  transport::Writer<geometry_msgs::msg::PoseWithCovarianceStamped> pose_;
  transport::Writer<tf2_msgs::msg::TFMessage> tf_;
  transport::Writer<sensor_msgs::msg::PointCloud2> matched_;
  transport::Writer<diagnostic_msgs::msg::DiagnosticArray> status_;
};

}  // namespace ndtloc::pipeline
