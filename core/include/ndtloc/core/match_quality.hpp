// Two statistics of a match whose meaning does not depend on the sensor, the map's density or the
// voxel size, so that the localizer's decisions hold on data it was never tuned on:
//  - fit: the match's NVTL against the NVTL of points drawn from the map's own Gaussians. A point
//    whose Mahalanobis distance is chi-square with D degrees of freedom (D = 3 for voxels, 2 for the
//    2-D NDT's cells) scores on average E[exp(-d2/2 m)] = (1 + d2)^(-D/2) of the best score -d1
//    (eq. 6.9), so fit 1 means: the scan lies on the map as well as the map's own points do. Right
//    matches of real scans fit 0.4-1.2, of simulated ones ~1.15; matches in the wrong place 0.2-0.66.
//  - sharpness: how firmly the match pins the horizontal position, as the share of its score that a
//    move of one voxel along its weakest horizontal axis costs, by the score's own curvature
//    (1/2 res^2 / sigma_long^2 of the Laplace covariance, over the score). Independent of the number
//    of points (curvature and score both grow with them) and of the voxel size (the move is one
//    voxel). A clear view of a street is 1.5-9; a corridor, or a wrong match that sits on the ground
//    alone, well under 1.
#pragma once

#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/ndt_score.hpp"

namespace ndtloc {

// The NVTL of points drawn from the map's own Gaussians: the scale `fit` is measured on.
double own_points_nvtl(const NdtConstants& constants, int dimensions);

// Sets r.fit, r.sharpness and r.weak_axis from r's NVTL, score and covariance, for a map of
// `resolution` (voxel or cell edge) scored with `constants`.
void rate_match(NdtResult& r, const NdtConstants& constants, double resolution, int dimensions);

// The share of r's source points that found a voxel (0 with none): NVTL and fit average over those
// alone, so this says how much of the scan they speak for.
double coverage(const NdtResult& r);

}  // namespace ndtloc
