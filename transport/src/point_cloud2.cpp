#include "ndtloc/transport/point_cloud2.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <unordered_set>

namespace ndtloc::transport {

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

std::optional<PointCloud> to_point_cloud(const sensor_msgs::msg::PointCloud2& m, std::string& error) {
  const std::uint64_t width = m.width(), height = m.height(), point_step = m.point_step(), row_step = m.row_step();
  const auto fail = [&](std::string why) -> std::optional<PointCloud> {
    error = "PointCloud2 (" + std::to_string(width) + "x" + std::to_string(height) + ", point_step " +
            std::to_string(point_step) + ", row_step " + std::to_string(row_step) + ", " +
            std::to_string(m.data().size()) + " data bytes): " + std::move(why);
    return std::nullopt;
  };
  if (width * height > 0) {
    if (point_step == 0) return fail("point_step is 0");
    if (row_step < width * point_step) return fail("row_step is shorter than width * point_step");
    if (m.data().size() < height * row_step) return fail("data is shorter than row_step * height");
  }
  std::vector<Field> fields;
  std::vector<std::uint32_t> offsets;
  std::unordered_set<std::string> names;
  for (const auto& f : m.fields()) {
    const auto type = scalar_type_of_datatype(f.datatype());
    if (!type) return fail("field '" + f.name() + "' has unknown datatype " + std::to_string(f.datatype()));
    if (f.count() == 0) continue;  // declares nothing
    const std::uint64_t end = std::uint64_t{f.offset()} + std::uint64_t{size_of(*type)} * f.count();
    if (end > point_step) return fail("field '" + f.name() + "' ends at byte " + std::to_string(end) + ", past point_step");
    if (f.name().empty()) return fail("a field has no name");
    if (!names.insert(f.name()).second) return fail("field '" + f.name() + "' appears twice");
    fields.push_back({f.name(), *type, f.count()});
    offsets.push_back(f.offset());
  }
  PointCloud cloud(fields, width, height);
  const std::uint8_t* data = m.data().data();
  const bool swap = m.is_bigendian();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::size_t scalar = size_of(fields[i].type), bytes = fields[i].bytes_per_point();
    std::byte* out = cloud.column_bytes(i).data();
    for (std::uint64_t r = 0; r < height; ++r) {
      const std::uint8_t* row = data + r * row_step + offsets[i];
      for (std::uint64_t c = 0; c < width; ++c, out += bytes) {
        std::memcpy(out, row + c * point_step, bytes);
        if (swap && scalar > 1)
          for (std::size_t k = 0; k < bytes; k += scalar) std::reverse(out + k, out + k + scalar);
      }
    }
  }
  error.clear();
  return cloud;
}

sensor_msgs::msg::PointCloud2 to_point_cloud2(const PointCloud& cloud, const std_msgs::msg::Header& header) {
  sensor_msgs::msg::PointCloud2 m;
  m.header(header);
  m.height(static_cast<std::uint32_t>(cloud.height()));
  m.width(static_cast<std::uint32_t>(cloud.width()));
  std::uint32_t offset = 0;
  for (const Field& f : cloud.fields()) {
    const std::uint8_t datatype = point_field_datatype(f.type);
    if (datatype == 0)
      throw std::invalid_argument("PointCloud2 has no 64-bit integer type: field '" + f.name + "' is " +
                                  std::string(to_string(f.type)));
    sensor_msgs::msg::PointField pf;
    pf.name(f.name);
    pf.offset(offset);
    pf.datatype(datatype);
    pf.count(f.count);
    m.fields().push_back(std::move(pf));
    offset += static_cast<std::uint32_t>(f.bytes_per_point());
  }
  m.is_bigendian(false);
  m.point_step(offset);
  m.row_step(static_cast<std::uint32_t>(offset * cloud.width()));
  m.data().resize(static_cast<std::size_t>(offset) * cloud.size());
  std::uint8_t* data = m.data().data();
  std::uint32_t field_offset = 0;
  for (std::size_t i = 0; i < cloud.fields().size(); ++i) {
    const std::size_t bytes = cloud.fields()[i].bytes_per_point();
    const std::byte* in = cloud.column_bytes(i).data();
    for (std::size_t p = 0; p < cloud.size(); ++p) std::memcpy(data + p * offset + field_offset, in + p * bytes, bytes);
    field_offset += static_cast<std::uint32_t>(bytes);
  }
  m.is_dense(count_non_finite(cloud) == 0);
  return m;
}

void to_point_cloud2(std::span<const Eigen::Vector3f> points, const std_msgs::msg::Header& header,
                     const Eigen::Matrix4f& transform, sensor_msgs::msg::PointCloud2& m) {
  m.header(header);
  m.height(1);
  m.width(static_cast<std::uint32_t>(points.size()));
  m.fields().resize(3);
  for (std::uint32_t k = 0; k < 3; ++k) {
    sensor_msgs::msg::PointField& pf = m.fields()[k];
    pf.name().assign(1, static_cast<char>('x' + k));
    pf.offset(4 * k);
    pf.datatype(point_field_datatype(ScalarType::Float32));
    pf.count(1);
  }
  m.is_bigendian(false);
  m.point_step(12);
  m.row_step(static_cast<std::uint32_t>(12 * points.size()));
  m.data().resize(12 * points.size());  // a message used again keeps its buffer
  const Eigen::Matrix3f r = transform.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = transform.topRightCorner<3, 1>();
  bool finite = true;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f p = r * points[i] + t;
    finite = finite && p.allFinite();
    std::memcpy(m.data().data() + 12 * i, p.data(), 12);
  }
  m.is_dense(finite);
}

sensor_msgs::msg::PointCloud2 to_point_cloud2(std::span<const Eigen::Vector3f> points, const std_msgs::msg::Header& header,
                                              const Eigen::Matrix4f& transform) {
  sensor_msgs::msg::PointCloud2 m;
  to_point_cloud2(points, header, transform, m);
  return m;
}

}  // namespace ndtloc::transport
