// A point cloud as named, typed columns (structure of arrays).
//
// Each field (x, y, z, intensity, rgb, normal_x, a 64-byte descriptor, ...) is stored in a contiguous
// block of its own, in the field's original scalar type, so that readers keep every field bit for bit
// and hot loops read x, y and z as plain float arrays. Organized clouds (height > 1) keep row-major
// order: point (row r, column c) is index r * width + c.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "ndtloc/core/byte_buffer.hpp"

namespace ndtloc {

enum class ScalarType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

constexpr std::size_t size_of(ScalarType t) {
  switch (t) {
    case ScalarType::Int8: case ScalarType::UInt8: return 1;
    case ScalarType::Int16: case ScalarType::UInt16: return 2;
    case ScalarType::Int32: case ScalarType::UInt32: case ScalarType::Float32: return 4;
    case ScalarType::Int64: case ScalarType::UInt64: case ScalarType::Float64: return 8;
  }
  return 0;
}
constexpr bool is_floating(ScalarType t) { return t == ScalarType::Float32 || t == ScalarType::Float64; }
constexpr bool is_signed(ScalarType t) {
  return t == ScalarType::Int8 || t == ScalarType::Int16 || t == ScalarType::Int32 || t == ScalarType::Int64 ||
         is_floating(t);
}
std::string_view to_string(ScalarType t);  // "float32", "uint8", ...

template <class T> constexpr ScalarType scalar_type_of() {
  if constexpr (std::is_same_v<T, std::int8_t>) return ScalarType::Int8;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return ScalarType::UInt8;
  else if constexpr (std::is_same_v<T, std::int16_t>) return ScalarType::Int16;
  else if constexpr (std::is_same_v<T, std::uint16_t>) return ScalarType::UInt16;
  else if constexpr (std::is_same_v<T, std::int32_t>) return ScalarType::Int32;
  else if constexpr (std::is_same_v<T, std::uint32_t>) return ScalarType::UInt32;
  else if constexpr (std::is_same_v<T, std::int64_t>) return ScalarType::Int64;
  else if constexpr (std::is_same_v<T, std::uint64_t>) return ScalarType::UInt64;
  else if constexpr (std::is_same_v<T, float>) return ScalarType::Float32;
  else if constexpr (std::is_same_v<T, double>) return ScalarType::Float64;
  else static_assert(!sizeof(T), "not a point field scalar type");
}

// Calls fn(T{}) with the C++ type of t, so that type switches are written once.
template <class Fn> decltype(auto) visit_scalar_type(ScalarType t, Fn&& fn) {
  switch (t) {
    case ScalarType::Int8: return fn(std::int8_t{});
    case ScalarType::UInt8: return fn(std::uint8_t{});
    case ScalarType::Int16: return fn(std::int16_t{});
    case ScalarType::UInt16: return fn(std::uint16_t{});
    case ScalarType::Int32: return fn(std::int32_t{});
    case ScalarType::UInt32: return fn(std::uint32_t{});
    case ScalarType::Int64: return fn(std::int64_t{});
    case ScalarType::UInt64: return fn(std::uint64_t{});
    case ScalarType::Float32: return fn(float{});
    case ScalarType::Float64: break;
  }
  return fn(double{});
}

// One field of a point: `count` scalars of `type` (count > 1 for histograms and descriptors).
struct Field {
  std::string name;
  ScalarType type = ScalarType::Float32;
  std::uint32_t count = 1;

  std::size_t bytes_per_point() const { return size_of(type) * count; }
  friend bool operator==(const Field&, const Field&) = default;
};

// Acquisition viewpoint, as PCD's VIEWPOINT: origin, then orientation as a unit quaternion (w, x, y, z).
struct Viewpoint {
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 4> orientation{1, 0, 0, 0};
  friend bool operator==(const Viewpoint&, const Viewpoint&) = default;
};

class PointCloud {
 public:
  PointCloud() = default;
  // Columns are allocated but not initialised: the caller fills every byte.
  PointCloud(std::vector<Field> fields, std::size_t width, std::size_t height = 1);

  std::size_t size() const { return width_ * height_; }
  bool empty() const { return size() == 0; }
  std::size_t width() const { return width_; }
  std::size_t height() const { return height_; }
  bool is_organized() const { return height_ > 1; }

  const std::vector<Field>& fields() const { return fields_; }
  // Index of the field called `name`, or -1.
  int field_index(std::string_view name) const;
  bool has_field(std::string_view name) const { return field_index(name) >= 0; }

  // Raw bytes of field i: size() * fields()[i].bytes_per_point() bytes, point-major.
  std::span<std::byte> column_bytes(std::size_t i) { return {columns_[i], bytes_of(i)}; }
  std::span<const std::byte> column_bytes(std::size_t i) const { return {columns_[i], bytes_of(i)}; }

  // All columns as one span, field after field, when they lie back to back (as a PCD binary_compressed
  // block does, so a reader can decompress straight into the cloud); empty otherwise.
  std::span<std::byte> field_major_bytes();

  // Typed view of a field; empty when absent. Throws std::invalid_argument when the field exists with
  // another scalar type, since reinterpreting would silently return garbage.
  template <class T> std::span<const T> column(std::string_view name) const {
    const int i = typed_index(name, scalar_type_of<T>());
    if (i < 0) return {};
    return {reinterpret_cast<const T*>(columns_[i]), size() * fields_[i].count};
  }
  template <class T> std::span<T> column(std::string_view name) {
    const int i = typed_index(name, scalar_type_of<T>());
    if (i < 0) return {};
    return {reinterpret_cast<T*>(columns_[i]), size() * fields_[i].count};
  }

  // Appends an uninitialised field; throws if a field of that name exists.
  void add_field(Field field);
  // Drops all points but those listed (in that order); the result is unorganized (height 1).
  PointCloud select(std::span<const std::size_t> indices) const;

  Viewpoint viewpoint;

  PointCloud(const PointCloud& other);
  PointCloud& operator=(const PointCloud& other);
  PointCloud(PointCloud&&) noexcept = default;
  PointCloud& operator=(PointCloud&&) noexcept = default;

 private:
  std::size_t bytes_of(std::size_t i) const { return size() * fields_[i].bytes_per_point(); }
  int typed_index(std::string_view name, ScalarType wanted) const;
  void check_new_field(const Field& field) const;
  // Lays out the columns of fields_[first...] in one new block, each aligned for its scalar type.
  void allocate_columns(std::size_t first);

  std::vector<Field> fields_;
  std::vector<ByteBuffer> blocks_;     // storage, uninitialised until a reader or the caller fills it
  std::vector<std::byte*> columns_;    // columns_[i] holds fields_[i], inside one of blocks_
  std::size_t width_ = 0;
  std::size_t height_ = 0;
};

// Points whose x, y or z is NaN or infinite (the PCL definition of an invalid point).
// 0 when the cloud has no floating x/y/z fields.
std::size_t count_non_finite(const PointCloud& cloud);

// Axis-aligned bounds of the points with finite x, y and z; `valid` is false when there are none.
struct Bounds {
  std::array<double, 3> min{0, 0, 0};
  std::array<double, 3> max{0, 0, 0};
  bool valid = false;
};
Bounds finite_bounds(const PointCloud& cloud);

// The same cloud without its non-finite points (see count_non_finite); unorganized when any were dropped.
PointCloud drop_non_finite(const PointCloud& cloud);

// Reads field `name` (first scalar of each point) converted to double; empty when absent.
std::vector<double> column_as_double(const PointCloud& cloud, std::string_view name);

}  // namespace ndtloc
