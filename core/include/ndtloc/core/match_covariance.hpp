// How uncertain a good match's pose is, as the covariance a filter weights it by.
//
// The Laplace approximation (−H⁻¹ of the score, NdtResult::covariance) is over-confident: it shrinks
// as 1/N with the scan's points, while a match's error on scans with exact ground truth does not
// shrink so (it is much the same on consecutive keyframes: it belongs to the place) and follows the
// downsampling leaf (half the leaf, half the error). Much of it is where the leaf's grid happens to
// cut the scan's surfaces. `Resample` measures that directly: the scan downsampled again on a grid
// shifted by half a leaf and matched from the pose found gives a second estimate whose error is drawn
// from the same spread (one Newton step from the pose finds it: the difference is millimetres, where
// the score is quadratic); two draws e1, e2 of an error of covariance S differ by Δ of covariance 2S, so
//   Σ = Σ_Laplace + Δ Δᵀ / 2,
// the Laplace part holding the directions Δ does not sample.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/pose.hpp"

namespace ndtloc {

enum class CovarianceMode : std::uint8_t {
  Fixed,          // configured standard deviations, as Autoware's fixed 0.0225 m²
  Laplace,        // −H⁻¹ of the score (NdtResult::covariance)
  Resample,       // Laplace + Δ Δᵀ / 2 from the scan downsampled on a shifted grid (above)
  MultiNdt,       // Autoware's: the spread of matches started at offsets around the pose found
  MultiNdtScore,  // Autoware's: the offsets weighted by their scores (a softmax with a temperature)
};
// "fixed", "laplace", "resample", "multi_ndt", "multi_ndt_score"
std::string_view to_string(CovarianceMode mode);
std::optional<CovarianceMode> parse_covariance_mode(std::string_view name);

// The difference of two poses in the axes of NdtResult::covariance: translation, then the rotation
// from `a` to `b` as a vector about the map's X, Y, Z.
Vector6d pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// Autoware's multi-NDT starts (its default offset model): (0, ±0.5), (±0.5, 0), (±1, 0) metres in
// the axes of the Laplace ellipse (x along its long axis), turned into the map and added to the
// match's position.
std::array<Eigen::Vector2d, 6> multi_ndt_starts(const NdtResult& match);

// The (x, y) covariance of the positions about their mean (Autoware's MULTI_NDT, the match's own
// position among them).
Eigen::Matrix2d spread_of(std::span<const Eigen::Vector2d> positions);

// Autoware's MULTI_NDT_SCORE: the starts around `at` weighted by exp((score / score_at_match - 1) /
// temperature), the match itself weighing exp(0); the weighted second moment about `at`.
Eigen::Matrix2d score_weighted_spread(const Eigen::Vector2d& at, std::span<const Eigen::Vector2d> starts,
                                      std::span<const double> scores, double score_at_match, double temperature);

// The match's covariance with its (x, y) block replaced by `xy` and their cross terms dropped.
Matrix6d with_horizontal(const Matrix6d& covariance, const Eigen::Matrix2d& xy);

// Σ_Laplace of `match` + Δ Δᵀ / 2, Δ the difference from match.pose to `resampled` (the optimum of
// the same scan downsampled on the shifted grid, near match.pose); match.covariance alone when the
// match's is not valid.
Matrix6d resampled_covariance(const NdtResult& match, const Eigen::Isometry3d& resampled);

}  // namespace ndtloc
