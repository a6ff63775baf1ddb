#include "ndtloc/transport/point_cloud2.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace ndtloc::transport {

std::optional<PointCloud> to_point_cloud(const sensor_msgs::msg::PointCloud2& m, std::string& error) {
  std::vector<PackedField> fields;
  fields.reserve(m.fields().size());
  for (const auto& f : m.fields()) fields.push_back({f.name(), f.offset(), f.datatype(), f.count()});
  PackedCloud packed;
  packed.width = m.width();
  packed.height = m.height();
  packed.point_step = m.point_step();
  packed.row_step = m.row_step();
  packed.big_endian = m.is_bigendian();
  packed.fields = fields;
  packed.data = std::as_bytes(std::span(m.data()));
  return unpack_cloud(packed, error);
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
