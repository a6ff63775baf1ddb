#include "ndtloc/core/point_cloud.hpp"

#include "ndtloc/core/point_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace ndtloc {

std::string_view to_string(ScalarType t) {
  switch (t) {
    case ScalarType::Int8: return "int8";
    case ScalarType::UInt8: return "uint8";
    case ScalarType::Int16: return "int16";
    case ScalarType::UInt16: return "uint16";
    case ScalarType::Int32: return "int32";
    case ScalarType::UInt32: return "uint32";
    case ScalarType::Int64: return "int64";
    case ScalarType::UInt64: return "uint64";
    case ScalarType::Float32: return "float32";
    case ScalarType::Float64: return "float64";
  }
  return "?";
}

PointCloud::PointCloud(std::vector<Field> fields, std::size_t width, std::size_t height)
    : width_(width), height_(height) {
  if (width != 0 && height > std::numeric_limits<std::size_t>::max() / width)
    throw std::length_error("PointCloud: width * height overflows");
  for (auto& f : fields) {
    check_new_field(f);
    fields_.push_back(std::move(f));
  }
  allocate_columns(0);
}

PointCloud::PointCloud(const PointCloud& other)
    : viewpoint(other.viewpoint), fields_(other.fields_), width_(other.width_), height_(other.height_) {
  allocate_columns(0);
  for (std::size_t i = 0; i < fields_.size(); ++i)
    if (bytes_of(i) != 0) std::memcpy(columns_[i], other.columns_[i], bytes_of(i));
}

PointCloud& PointCloud::operator=(const PointCloud& other) {
  if (this != &other) *this = PointCloud(other);
  return *this;
}

void PointCloud::allocate_columns(std::size_t first) {
  std::vector<std::size_t> offsets;
  std::size_t total = 0;
  for (std::size_t i = first; i < fields_.size(); ++i) {
    const std::size_t align = size_of(fields_[i].type);
    total = (total + align - 1) / align * align;
    offsets.push_back(total);
    total += bytes_of(i);
  }
  // Uninitialised: a 10M-point map should not pay for zeroing memory the reader overwrites at once.
  ByteBuffer& block = blocks_.emplace_back(total);
  for (std::size_t off : offsets) columns_.push_back(block.data() + off);
}

std::span<std::byte> PointCloud::field_major_bytes() {
  if (fields_.empty()) return {};
  std::size_t total = bytes_of(0);
  for (std::size_t i = 1; i < fields_.size(); ++i) {
    if (columns_[i] != columns_[i - 1] + bytes_of(i - 1)) return {};
    total += bytes_of(i);
  }
  return {columns_[0], total};
}

int PointCloud::field_index(std::string_view name) const {
  for (std::size_t i = 0; i < fields_.size(); ++i)
    if (fields_[i].name == name) return static_cast<int>(i);
  return -1;
}

int PointCloud::typed_index(std::string_view name, ScalarType wanted) const {
  const int i = field_index(name);
  if (i >= 0 && fields_[i].type != wanted)
    throw std::invalid_argument("field '" + std::string(name) + "' is " + std::string(to_string(fields_[i].type)) +
                                ", not " + std::string(to_string(wanted)));
  return i;
}

void PointCloud::check_new_field(const Field& field) const {
  if (field.count == 0) throw std::invalid_argument("field '" + field.name + "' has count 0");
  if (has_field(field.name) && !field.name.empty() && field.name != "_")
    throw std::invalid_argument("duplicate field '" + field.name + "'");
  if (size() != 0 && field.bytes_per_point() > std::numeric_limits<std::size_t>::max() / size())
    throw std::length_error("field '" + field.name + "' is too large");
}

void PointCloud::add_field(Field field) {
  check_new_field(field);
  fields_.push_back(std::move(field));
  allocate_columns(fields_.size() - 1);
}

PointCloud PointCloud::select(std::span<const std::size_t> indices) const {
  PointCloud out(fields_, indices.size(), 1);
  out.viewpoint = viewpoint;
  for (std::size_t f = 0; f < fields_.size(); ++f) {
    const std::size_t stride = fields_[f].bytes_per_point();
    const std::byte* src = columns_[f];
    std::byte* dst = out.columns_[f];
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, indices.size(), 1 << 14), [&](const auto& r) {
      for (std::size_t k = r.begin(); k != r.end(); ++k) {
        if (indices[k] >= size()) throw std::out_of_range("PointCloud::select: index out of range");
        std::memcpy(dst + k * stride, src + indices[k] * stride, stride);
      }
    });
  }
  return out;
}

namespace {

// Calls fn(x, y, z) with typed spans when the cloud has x, y, z of one floating type.
template <class Fn> auto with_xyz(const PointCloud& cloud, Fn&& fn) -> decltype(fn(std::span<const float>{}, std::span<const float>{}, std::span<const float>{})) {
  const int ix = cloud.field_index("x"), iy = cloud.field_index("y"), iz = cloud.field_index("z");
  using R = decltype(fn(std::span<const float>{}, std::span<const float>{}, std::span<const float>{}));
  if (ix < 0 || iy < 0 || iz < 0) return R{};
  const ScalarType t = cloud.fields()[ix].type;
  if (cloud.fields()[iy].type != t || cloud.fields()[iz].type != t) return R{};
  if (cloud.fields()[ix].count != 1 || cloud.fields()[iy].count != 1 || cloud.fields()[iz].count != 1) return R{};
  if (t == ScalarType::Float32)
    return fn(cloud.column<float>("x"), cloud.column<float>("y"), cloud.column<float>("z"));
  if (t == ScalarType::Float64)
    return fn(cloud.column<double>("x"), cloud.column<double>("y"), cloud.column<double>("z"));
  return R{};
}

template <class T> bool finite3(T x, T y, T z) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }

constexpr std::size_t kGrain = 1 << 15;

}  // namespace

std::size_t count_non_finite(const PointCloud& cloud) {
  return with_xyz(cloud, [](auto xs, auto ys, auto zs) -> std::size_t {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, xs.size(), kGrain), std::size_t{0},
        [&](const auto& r, std::size_t n) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) n += !finite3(xs[i], ys[i], zs[i]);
          return n;
        },
        [](std::size_t a, std::size_t b) { return a + b; });
  });
}

Bounds finite_bounds(const PointCloud& cloud) {
  return with_xyz(cloud, [](auto xs, auto ys, auto zs) -> Bounds {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const Bounds identity{{inf, inf, inf}, {-inf, -inf, -inf}, false};
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, xs.size(), kGrain), identity,
        [&](const auto& r, Bounds b) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) {
            if (!finite3(xs[i], ys[i], zs[i])) continue;
            const double p[3] = {double(xs[i]), double(ys[i]), double(zs[i])};
            for (int k = 0; k < 3; ++k) {
              b.min[k] = std::min(b.min[k], p[k]);
              b.max[k] = std::max(b.max[k], p[k]);
            }
            b.valid = true;
          }
          return b;
        },
        [](Bounds a, const Bounds& b) {
          for (int k = 0; k < 3; ++k) {
            a.min[k] = std::min(a.min[k], b.min[k]);
            a.max[k] = std::max(a.max[k], b.max[k]);
          }
          a.valid = a.valid || b.valid;
          return a;
        });
  });
}

PointCloud drop_non_finite(const PointCloud& cloud) {
  if (count_non_finite(cloud) == 0) return cloud;  // also covers clouds without floating x/y/z
  std::vector<std::size_t> keep = with_xyz(cloud, [](auto xs, auto ys, auto zs) {
    std::vector<std::size_t> idx;
    idx.reserve(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i)
      if (finite3(xs[i], ys[i], zs[i])) idx.push_back(i);
    return idx;
  });
  return cloud.select(keep);
}

std::vector<double> column_as_double(const PointCloud& cloud, std::string_view name) {
  const int i = cloud.field_index(name);
  if (i < 0) return {};
  const Field& f = cloud.fields()[i];
  const std::byte* base = cloud.column_bytes(i).data();
  std::vector<double> out(cloud.size());
  visit_scalar_type(f.type, [&]<class T>(T) {
    for (std::size_t p = 0; p < out.size(); ++p) {
      T v;
      std::memcpy(&v, base + p * f.bytes_per_point(), sizeof(T));
      out[p] = static_cast<double>(v);
    }
  });
  return out;
}

std::optional<PointView> PointView::of(const PointCloud& cloud) {
  const float* xyz[3] = {};
  for (int a = 0; a < 3; ++a) {
    const char* name = a == 0 ? "x" : a == 1 ? "y" : "z";
    const int i = cloud.field_index(name);
    if (i < 0 || cloud.fields()[static_cast<std::size_t>(i)].type != ScalarType::Float32 ||
        cloud.fields()[static_cast<std::size_t>(i)].count != 1)
      return std::nullopt;
    xyz[a] = cloud.column<float>(name).data();
  }
  return PointView(xyz[0], xyz[1], xyz[2], cloud.size());
}

}  // namespace ndtloc
