#include "ndtloc/core/packed_cloud.hpp"

#include <algorithm>
#include <cstring>
#include <unordered_set>
#include <vector>

namespace ndtloc {

std::uint8_t point_field_datatype(ScalarType type) {
  switch (type) {
    case ScalarType::Int8: return 1;
    case ScalarType::UInt8: return 2;
    case ScalarType::Int16: return 3;
    case ScalarType::UInt16: return 4;
    case ScalarType::Int32: return 5;
    case ScalarType::UInt32: return 6;
    case ScalarType::Float32: return 7;
    case ScalarType::Float64: return 8;
    case ScalarType::Int64:
    case ScalarType::UInt64: return 0;
  }
  return 0;
}

std::optional<ScalarType> scalar_type_of_datatype(std::uint8_t datatype) {
  switch (datatype) {
    case 1: return ScalarType::Int8;
    case 2: return ScalarType::UInt8;
    case 3: return ScalarType::Int16;
    case 4: return ScalarType::UInt16;
    case 5: return ScalarType::Int32;
    case 6: return ScalarType::UInt32;
    case 7: return ScalarType::Float32;
    case 8: return ScalarType::Float64;
  }
  return std::nullopt;
}

std::optional<PointCloud> unpack_cloud(const PackedCloud& m, std::string& error) {
  const std::uint64_t width = m.width, height = m.height, point_step = m.point_step, row_step = m.row_step;
  const auto fail = [&](std::string why) -> std::optional<PointCloud> {
    error = "PointCloud2 (" + std::to_string(width) + "x" + std::to_string(height) + ", point_step " +
            std::to_string(point_step) + ", row_step " + std::to_string(row_step) + ", " +
            std::to_string(m.data.size()) + " data bytes): " + std::move(why);
    return std::nullopt;
  };
  if (width * height > 0) {
    if (point_step == 0) return fail("point_step is 0");
    if (row_step < width * point_step) return fail("row_step is shorter than width * point_step");
    if (m.data.size() < height * row_step) return fail("data is shorter than row_step * height");
  }
  std::vector<Field> fields;
  std::vector<std::uint32_t> offsets;
  std::unordered_set<std::string> names;
  std::uint64_t field_bytes = 0;  // a point's, over all fields
  for (const PackedField& f : m.fields) {
    const auto type = scalar_type_of_datatype(f.datatype);
    if (!type) return fail("field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    if (f.count == 0) continue;  // declares nothing
    const std::uint64_t end = std::uint64_t{f.offset} + std::uint64_t{size_of(*type)} * f.count;
    if (end > point_step) return fail("field '" + f.name + "' ends at byte " + std::to_string(end) + ", past point_step");
    // Fields that together take more than a point's bytes overlap: refused, since thousands of
    // them over one byte would unpack a small message into gigabytes.
    field_bytes += std::uint64_t{size_of(*type)} * f.count;
    if (field_bytes > point_step) return fail("the fields take more than point_step bytes a point (they overlap)");
    if (f.name.empty()) return fail("a field has no name");
    if (!names.insert(f.name).second) return fail("field '" + f.name + "' appears twice");
    fields.push_back({f.name, *type, f.count});
    offsets.push_back(f.offset);
  }
  PointCloud cloud(fields, width, height);
  if (width * height == 0) {  // no points: not a row to walk (a height of 4e9 with width 0 took minutes)
    error.clear();
    return cloud;
  }
  const std::byte* data = m.data.data();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::size_t scalar = size_of(fields[i].type), bytes = fields[i].bytes_per_point();
    std::byte* out = cloud.column_bytes(i).data();
    for (std::uint64_t r = 0; r < height; ++r) {
      const std::byte* row = data + r * row_step + offsets[i];
      for (std::uint64_t c = 0; c < width; ++c, out += bytes) {
        std::memcpy(out, row + c * point_step, bytes);
        if (m.big_endian && scalar > 1)
          for (std::size_t k = 0; k < bytes; k += scalar) std::reverse(out + k, out + k + scalar);
      }
    }
  }
  error.clear();
  return cloud;
}

}  // namespace ndtloc
