// localization_monitor: a localizer's /localized_pose (geometry_msgs/PoseWithCovarianceStamped) and
// the wheels' /odom (nav_msgs/Odometry) -> /diagnostics: the matcher's own two localization monitors
// (runtime/matcher_diagnostics.hpp), as Autoware runs its localization_error_monitor and
// pose_instability_detector beside the localizer - for a localizer in another process, or not ours.
// Each pose is judged by its covariance's error ellipse, and against the wheels' dead reckoning
// from the pose a window before; a pose whose own ellipse is within its limits can start a window.
// Parameters: pose_topic, odometry_topic, and the daemon's `diagnostics` and `localizer` (motion
// noise) sections, nested under ros__parameters.
#include <cstdio>

#include "ndtloc/core/error_ellipse.hpp"
#include "ndtloc/core/pose_instability.hpp"
#include "ndtloc/runtime/localization_publisher.hpp"
#include "ndtloc/runtime/matcher_diagnostics.hpp"
#include "ndtloc/runtime/node_main.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/runtime/scan_queue.hpp"
#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/runtime/twist_subscription.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"

namespace {

using namespace ndtloc;

struct Pose {
  double stamp = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

// The status's values, in this order.
constexpr const char* kKeys[] = {"error_ellipse_long_m", "error_ellipse_lateral_m", "error_ellipse_long_axis_deg",
                                 "instability_chi_square", "instability_across_m", "instability_heading_deg",
                                 "error_ellipse", "pose_instability"};

void run(const runtime::RosParameters& p, transport::Participant& participant) {
  const runtime::SessionOptions o = runtime::read_session_options(p);
  const runtime::DiagnosticsOptions& d = o.diagnostics;
  const std::string pose_topic = p.text("pose_topic", "/localized_pose");
  const std::string odometry_topic = p.text("odometry_topic", o.odometry_topic.empty() ? "/odom" : o.odometry_topic);
  runtime::TwistSubscription wheels(participant, odometry_topic);
  // The middleware's thread only queues: the odometry a pose waits for comes on it too.
  runtime::BoundedQueue<Pose> queue(16, true);
  auto reader = participant.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      pose_topic, transport::Qos::system_default(),
      [&](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo&) {
        Pose pose;
        pose.stamp = runtime::from_ns(transport::to_nanoseconds(m.header().stamp()));
        pose.pose = transport::to_isometry(m.pose().pose());
        pose.covariance = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(m.pose().covariance().data());
        queue.push(std::move(pose));
      });
  auto writer = participant.writer<diagnostic_msgs::msg::DiagnosticArray>("/diagnostics", transport::Qos::system_default());
  diagnostic_msgs::msg::DiagnosticArray message;
  diagnostic_msgs::msg::DiagnosticStatus& status = message.status().emplace_back();
  status.name("ndtloc: " + p.node());
  for (const char* key : kKeys) status.values().emplace_back().key(key);

  PoseInstabilityMonitor instability(d.instability, o.localizer.motion);
  std::optional<double> previous;
  std::uint64_t poses = 0, ellipse_alarms = 0, instability_alarms = 0, checked = 0;
  std::string text;
  std::fprintf(stderr, "localization_monitor: %s and %s -> /diagnostics\n", pose_topic.c_str(), odometry_topic.c_str());
  while (!runtime::stop_requested()) {
    const auto pose = queue.pop(std::chrono::milliseconds(100));
    if (!pose) continue;
    // The wheels' twist since the previous pose (waiting a little for the samples that cover it).
    std::optional<Twist> twist;
    if (previous && pose->stamp > *previous) {
      wheels.wait_past(pose->stamp, std::chrono::duration<double, std::milli>(o.odometry_wait_ms));
      twist = wheels.mean_twist(*previous, pose->stamp);
    }
    previous = pose->stamp;
    const ErrorEllipse ellipse = error_ellipse(pose->covariance, pose->pose, d.ellipse_scale);
    const DiagnosticLevel ellipse_at = runtime::ellipse_level(ellipse, d);
    const auto check = instability.add(pose->stamp, pose->pose, pose->covariance, ellipse_at == DiagnosticLevel::Ok, twist);
    const DiagnosticLevel instability_at = runtime::instability_level(check, d);
    ++poses, checked += check.has_value();
    ellipse_alarms += ellipse_at != DiagnosticLevel::Ok, instability_alarms += instability_at != DiagnosticLevel::Ok;

    message.header().stamp(transport::to_time(runtime::to_ns(pose->stamp)));
    const DiagnosticLevel level = worst(ellipse_at, instability_at);
    status.level(static_cast<std::uint8_t>(level));
    text.assign(to_string(level));
    runtime::describe_monitors(ellipse, ellipse_at, check, instability_at, text);
    status.message(text);
    constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
    const double numbers[] = {ellipse.long_radius,
                              ellipse.lateral,
                              ellipse.long_axis * 180 / M_PI,
                              check ? check->chi_square : kNone,
                              check ? check->across : kNone,
                              check ? check->heading * 180 / M_PI : kNone};
    runtime::set_numbers(status, 0, numbers);
    status.values()[std::size(numbers)].value().assign(to_string(ellipse_at));
    status.values()[std::size(numbers) + 1].value().assign(to_string(instability_at));
    writer.write(message);
  }
  std::fprintf(stderr, "localization_monitor: %llu poses, error ellipse beyond its limits %llu, pose instability %llu of %llu checked\n",
               static_cast<unsigned long long>(poses), static_cast<unsigned long long>(ellipse_alarms),
               static_cast<unsigned long long>(instability_alarms), static_cast<unsigned long long>(checked));
}

}  // namespace

int main(int argc, char** argv) {
  return ndtloc::runtime::node_main(argc, argv, "localization_monitor",
                                    "/localized_pose + /odom -> /diagnostics (error ellipse, pose instability)", run);
}
