// What a scan matcher says of each scan, the daemon's and the ndt_scanmatcher node's alike:
// /localized_pose (always, with the grown covariance when the match was not good), /tf map ->
// base_link (good matches only), /scan_matched_pointcloud (when someone listens), and the matcher's
// status on /diagnostics (ROS 2's aggregator topic) and /ndt_status (the same message).
// With an odom frame, /tf carries map -> odom instead (REP-105: when an odometry source owns
// odom -> base_link, the localizer publishes the correction that puts odom in the map).
#pragma once

#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/localizer.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

struct ScanRecord;

// Writes `numbers` as %.6g (NaN: "nan", not measured) into status.values()[first ...], in place:
// the strings keep their buffers from one message to the next.
void set_numbers(diagnostic_msgs::msg::DiagnosticStatus& status, std::size_t first, std::span<const double> numbers);

class LocalizationPublisher {
 public:
  // `status_name` and `hardware_id` name the DiagnosticStatus. `publish_tf` false: no /tf at all.
  LocalizationPublisher(transport::Participant& participant, std::string map_frame, std::string base_frame,
                        std::string status_name, std::string hardware_id = "", std::string odom_frame = "",
                        bool publish_tf = true);

  // The pose, the transform and the matched scan (base_link points, moved into the map).
  // `odom_from_base`: odom -> base_link at `stamp`, for map -> odom; without it no /tf goes out.
  void publish(double stamp, const Localization& l, std::span<const Eigen::Vector3f> matched_points,
               const std::optional<Eigen::Isometry3d>& odom_from_base = std::nullopt);
  // The status of a matched scan: its verdict's level, `message`, and the record's key-values
  // (matcher_diagnostics.hpp).
  void publish_status(const ScanRecord& r, const std::string& message);

 private:
  bool publish_tf_;
  std::string map_frame_, base_frame_, status_name_, hardware_id_, odom_frame_;
  transport::Writer<geometry_msgs::msg::PoseWithCovarianceStamped> pose_;
  transport::Writer<tf2_msgs::msg::TFMessage> tf_;
  transport::Writer<sensor_msgs::msg::PointCloud2> matched_;
  transport::Writer<diagnostic_msgs::msg::DiagnosticArray> status_, diagnostics_;
  // The messages, kept and refilled: a warm publisher allocates nothing of its own per scan.
  geometry_msgs::msg::PoseWithCovarianceStamped pose_message_;
  tf2_msgs::msg::TFMessage tf_message_;
  sensor_msgs::msg::PointCloud2 cloud_message_;
  diagnostic_msgs::msg::DiagnosticArray status_message_;
};

}  // namespace ndtloc::runtime
