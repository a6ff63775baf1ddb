// Points packed as interleaved records with named, typed fields at byte offsets: the layout of
// sensor_msgs/PointCloud2, whichever container carries it (a DDS message, a ROS 1 bag, an MCAP file).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "ndtloc/core/point_cloud.hpp"

namespace ndtloc {

struct PackedField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  // PointField's INT8 = 1 ... FLOAT64 = 8
  std::uint32_t count = 1;
};

struct PackedCloud {
  std::uint32_t width = 0, height = 0, point_step = 0, row_step = 0;
  bool big_endian = false;
  std::span<const PackedField> fields;
  std::span<const std::byte> data;
};

// The cloud, or nullopt with `error` saying what does not add up (data shorter than row_step * height,
// a field outside point_step, an unknown datatype, ...). Never reads out of bounds. Fields keep their
// scalar type; organized layouts give organized clouds.
std::optional<PointCloud> unpack_cloud(const PackedCloud& packed, std::string& error);

// PointField datatype of a scalar type (0 for the 64-bit integers), and back (nullopt if unknown).
std::uint8_t point_field_datatype(ScalarType type);
std::optional<ScalarType> scalar_type_of_datatype(std::uint8_t datatype);

}  // namespace ndtloc
