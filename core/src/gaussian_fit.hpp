// The Gaussian of one voxel's or cell's points, the 3-D map's and the 2-D map's alike: the mean
// (Magnusson eq. 6.2), the sample covariance (eq. 6.3, as PCL) and its conditioning (eq. 6.11: the
// small eigenvalues raised to `ratio` times the largest), with the inverse. Private to core.
#pragma once

#include <cstdint>
#include <span>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace ndtloc::detail {

// point(i): the i-th point as Eigen::Matrix<double, N, 1>. False when the points do not span a
// valid Gaussian (all on one spot, or not finite).
template <int N, class PointAt>
bool fit_gaussian(std::span<const std::uint32_t> idx, PointAt&& point, double ratio, Eigen::Matrix<double, N, 1>& mean,
                  Eigen::Matrix<double, N, N>& covariance, Eigen::Matrix<double, N, N>& inverse) {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  Vector m = Vector::Zero();
  for (std::uint32_t i : idx) m += point(i);
  m /= static_cast<double>(idx.size());
  Matrix cov = Matrix::Zero();
  for (std::uint32_t i : idx) {
    const Vector d = point(i) - m;
    cov.noalias() += d * d.transpose();
  }
  cov /= static_cast<double>(idx.size() - 1);  // sample covariance, as PCL
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(cov);
  if (eig.info() != Eigen::Success) return false;
  Vector lambda = eig.eigenvalues();  // ascending
  if (!(lambda[N - 1] > 0) || !lambda.allFinite()) return false;
  // PCL drops voxels whose smallest eigenvalue comes out a rounding error below zero (a perfect plane);
  // raising it to the floor like any other small eigenvalue keeps them.
  lambda = lambda.cwiseMax(ratio * lambda[N - 1]);
  const Matrix& v = eig.eigenvectors();
  covariance = v * lambda.asDiagonal() * v.transpose();
  mean = m;
  inverse = v * lambda.cwiseInverse().asDiagonal() * v.transpose();
  return inverse.allFinite();
}

}  // namespace ndtloc::detail
