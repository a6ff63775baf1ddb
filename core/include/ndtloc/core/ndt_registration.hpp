// Point-to-distribution NDT registration (Magnusson 2009, ch. 6): Newton steps on the NDT score with a
// More–Thuente line search, in 6 DoF or in a planar 3 DoF mode (x, y, yaw; z, roll and pitch held).
//
// Pose parameterisation: Euler XYZ, p = (x, y, z, roll, pitch, yaw), T = Trans * Rx * Ry * Rz, as
// PCL and the thesis (eq. 6.17). Convergence: the applied step |Δp| (over all six, metres and radians,
// as ndt_omp and Autoware) below trans_epsilon.
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/simd.hpp"

namespace ndtloc {

struct NdtOptions {
  NeighbourSearch search = NeighbourSearch::Direct7;
  double outlier_ratio = 0.55;       // p_o of eq. 6.8
  double step_size = 0.1;            // longest step a Newton iteration may take (|Δp|)
  double trans_epsilon = 0.01;       // converged when |Δp| falls below this
  int max_iterations = 35;
  bool line_search = true;           // More–Thuente; off: the Newton step clamped to step_size
  bool planar = false;               // 3 DoF: x, y, yaw
  int threads = 0;                   // 0: all cores
  Simd simd = Simd::Auto;            // the score kernel's instruction set (Auto: the best the CPU has)
  // Guards: stop instead of running on.
  int oscillation_limit = 3;              // consecutive long steps turning back (cos < -0.9)
  double min_overlap_ratio = 0.05;        // of the source points, at least this many must find a voxel
  std::size_t min_overlap_points = 10;    // ... and at least this many
  double max_correction = std::numeric_limits<double>::infinity();  // metres the pose may move from the guess
};

enum class StopReason { Converged, MaxIterations, Oscillation, NotEnoughOverlap, Diverged, InvalidInput };
std::string_view to_string(StopReason reason);  // "converged", "max_iterations", "oscillation", ...

struct NdtResult {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // maps source points into the map frame
  int iterations = 0;
  int oscillations = 0;  // long steps that turned back on the one before (Autoware's oscillation count)
  bool converged = false;
  StopReason reason = StopReason::InvalidInput;
  std::string_view message;                  // why, for a person
  double transform_probability = 0;          // score / source points
  double nvtl = 0;                           // mean best single-voxel score of the matched points
  std::size_t source_points = 0;
  std::size_t matched_points = 0;            // source points that found a voxel at the final pose
  Matrix6d hessian = Matrix6d::Zero();       // of the score over p at the final pose
  // Laplace approximation (−H⁻¹), mapped to (x, y, z, rotation about map X, Y, Z); held dimensions of
  // the planar mode are 0. covariance_valid is false (and the diagonal large) when −H is not positive
  // definite.
  Matrix6d covariance = Matrix6d::Identity();
  bool covariance_valid = false;
  // How well it fits and how firmly it pins the horizontal position, on scales that mean the same on
  // every sensor and voxel size (match_quality.hpp): NVTL against the map's own points', and the
  // share of the score a one-voxel move along weak_axis (map x, y) costs.
  double fit = 0;
  double sharpness = 0;
  Eigen::Vector2d weak_axis = Eigen::Vector2d::UnitX();
  // 1 - the score one voxel away along weak_axis (the better side) over the score here: set by who
  // judges the match (ScanMatcher::rate_contrast), NaN until then.
  double contrast = std::numeric_limits<double>::quiet_NaN();
  double time_ms = 0;
};

class NdtRegistration {
 public:
  explicit NdtRegistration(NdtOptions options = {});
  ~NdtRegistration();
  NdtRegistration(NdtRegistration&&) noexcept;
  NdtRegistration& operator=(NdtRegistration&&) noexcept;

  const NdtOptions& options() const { return options_; }

  // Never throws for bad input: an empty source or map, a NaN guess, or a source that misses the map
  // give a not-converged result with the reason, and the guess as pose. `step_scale` multiplies
  // step_size and trans_epsilon (a coarse level of a pyramid moves in longer steps).
  NdtResult align(const NdtMap& map, std::span<const Eigen::Vector3f> source, const Eigen::Isometry3d& guess,
                  double step_scale = 1.0) const;
  // The score of the source at a pose (no derivatives), summed over its points, on this registration's
  // threads: what a match is compared with (match_contrast).
  double score_at(const NdtMap& map, std::span<const Eigen::Vector3f> source, const Eigen::Isometry3d& pose) const;
  // The pose one Newton step of the score from `pose` leads to (no longer than step_size; `pose` when
  // no point finds a voxel): near an optimum, where the score is quadratic, the optimum of this
  // source, at the cost of one evaluation.
  Eigen::Isometry3d newton_step_from(const NdtMap& map, std::span<const Eigen::Vector3f> source,
                                     const Eigen::Isometry3d& pose) const;

 private:
  NdtResult run(const NdtOptions& o, const NdtMap& map, std::span<const Eigen::Vector3f> source,
                const Eigen::Isometry3d& guess) const;
  struct Arena;  // a tbb::task_arena of options.threads threads
  NdtOptions options_;
  std::unique_ptr<Arena> arena_;
};

}  // namespace ndtloc
