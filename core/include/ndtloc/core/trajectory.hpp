// Timestamped poses, and how far an estimated trajectory is from a reference one: absolute
// trajectory error (translation and yaw) at the estimate's stamps, relative pose error over a
// travelled distance, and the share of poses within a bound. No alignment is applied: a localizer's
// poses are in the map frame, so the error is absolute.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace ndtloc {

struct StampedPose {
  double t = 0;                                        // seconds
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::vector<double> extra;                           // values of Trajectory::extra_names
};

struct Trajectory {
  std::vector<std::string> extra_names;  // e.g. latency_ms, iterations
  std::vector<StampedPose> poses;        // in time order
  // The index in StampedPose::extra of the column named `name`, if there is one.
  std::optional<std::size_t> column(std::string_view name) const;
};

// The columns a localizer's or filter's trajectory carries its pose's horizontal covariance in (m^2,
// map axes) and its heading's variance (rad^2), after its other columns.
inline constexpr std::string_view kCovarianceColumns[] = {"cov_xx", "cov_xy", "cov_yy", "cov_yawyaw"};
// And its state (TrackingState: 1 tracking), in a localizer's.
inline constexpr std::string_view kStateColumn = "state";
// Whether pose p of t was tracking, by t's state column (nullopt when t has none).
std::optional<bool> tracking_state(const Trajectory& t, const StampedPose& p);

// The pose at time t, interpolated (linear translation, slerp rotation) between the two poses around
// it when they are at most max_gap seconds apart; nullopt outside the trajectory or across a gap.
// A t within `same_stamp` seconds of a pose is that pose, however far its neighbours are.
std::optional<Eigen::Isometry3d> pose_at(const Trajectory& trajectory, double t, double max_gap, double same_stamp = 0);

// Stamps that went through text files and messages (~0.2 us of rounding near 1.5e9 s) and are the
// same stamp: how an estimate finds the reference pose of its own keyframe, keyframes far apart.
inline constexpr double kSameStamp = 1e-6;

// Yaw (rotation about z, radians) of a pose, and the wrapped difference a - b in (-pi, pi].
double yaw_of(const Eigen::Isometry3d& pose);
double angle_difference(double a, double b);

struct EvalOptions {
  double max_gap = 0.2;        // seconds between reference poses an estimate may fall into
  double rpe_distance = 10.0;  // metres travelled (on the reference) per relative pose error
  double bound_translation = 0.1, bound_yaw_deg = 0.5;
  // metres: the reference's own error (a SLAM run's poses), added to the estimate's covariance when
  // its consistency is judged.
  double reference_sigma = 0;
};

// 95 % of a 2-D Gaussian's normalised errors squared lie below this (chi-square, 2 degrees of freedom).
inline constexpr double kChiSquare2Dof95 = 5.991;

// Whether the estimate's covariance is as large as its error: the normalised estimation error squared
// of the horizontal position, e' S^-1 e (e the error, S its covariance plus the reference's own), over
// the matched poses that report one (a localizer's: tracking ones only).
struct Consistency {
  std::size_t count = 0;
  double within_95 = 0;  // share with NEES <= kChiSquare2Dof95: 0.95 when S is right
  double mean = 0;       // mean NEES: 2 when S is right
};

struct Statistics {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, max = 0, p99 = 0;
};
Statistics statistics(std::vector<double> values);

struct TrajectoryErrors {
  std::size_t estimated = 0, matched = 0;  // estimate poses, and those with a reference pose
  Statistics translation;                  // metres, per matched pose
  Statistics yaw_deg;                      // |yaw error|, degrees
  Statistics rpe;                          // metres, translation error of motion over rpe_distance
  // metres: how much the translation error changes from one matched pose to the next (|e_k - e_k-1|),
  // the jumps a consumer of the pose sees beyond the true motion, at whatever rate the estimate has.
  Statistics error_step;
  double within_bound = 0;                 // fraction of matched poses within both bounds
  std::vector<double> times, translation_errors, yaw_errors_deg;  // per matched pose, for plots
  std::vector<std::pair<std::string, Statistics>> extras;         // of the estimate's extra columns
  Consistency nees;                        // when the estimate has the covariance columns
};

TrajectoryErrors evaluate(const Trajectory& estimate, const Trajectory& reference, const EvalOptions& options = {});

}  // namespace ndtloc
