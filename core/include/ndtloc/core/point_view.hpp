// x, y, z of a set of points, read where they lie: three float columns with a common stride, so a
// PointCloud's fields (stride 1) and an array of Eigen::Vector3f (stride 3) are both seen without a
// copy. Cheap to copy; it owns nothing, and the points must outlive it. Points may be non-finite:
// who reads a view skips those (finite()).
#pragma once

#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace ndtloc {

class PointCloud;

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "a Vector3f array is read as stride-3 floats");

class PointView {
 public:
  PointView() = default;
  PointView(const float* x, const float* y, const float* z, std::size_t size, std::size_t stride = 1)
      : x_(x), y_(y), z_(z), size_(size), stride_(stride) {}
  // An array of points (Eigen::Vector3f is three packed floats).
  PointView(std::span<const Eigen::Vector3f> points)  // NOLINT: implicit, as a span would be
      : PointView(points.empty() ? nullptr : points.data()->data(), points.empty() ? nullptr : points.data()->data() + 1,
                  points.empty() ? nullptr : points.data()->data() + 2, points.size(), 3) {}
  PointView(const std::vector<Eigen::Vector3f>& points) : PointView(std::span<const Eigen::Vector3f>(points)) {}  // NOLINT

  // The cloud's x, y, z fields when they are float32 scalars (nullopt otherwise: convert with finite_points).
  static std::optional<PointView> of(const PointCloud& cloud);

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  float x(std::size_t i) const { return x_[i * stride_]; }
  float y(std::size_t i) const { return y_[i * stride_]; }
  float z(std::size_t i) const { return z_[i * stride_]; }
  Eigen::Vector3f operator[](std::size_t i) const { return {x(i), y(i), z(i)}; }
  bool finite(std::size_t i) const { return std::isfinite(x(i)) && std::isfinite(y(i)) && std::isfinite(z(i)); }

 private:
  const float *x_ = nullptr, *y_ = nullptr, *z_ = nullptr;
  std::size_t size_ = 0, stride_ = 1;
};

}  // namespace ndtloc
