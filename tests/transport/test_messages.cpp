// ROS 2 names, the CDR bytes of the generated types, and the PointCloud2 / geometry conversions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/laser_scan.hpp"
#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "std_msgs/msg/HeaderPubSubTypes.h"
#include "sensor_msgs/msg/LaserScanPubSubTypes.h"
#include "geometry_msgs/msg/PoseWithCovarianceStampedPubSubTypes.h"
#include "autoware_map_msgs/srv/GetDifferentialPointCloudMap_RequestPubSubTypes.h"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using transport::dds_topic_name;

TEST(RosNames, TopicsAndTypes) {
  EXPECT_EQ(dds_topic_name("/lidar_points"), "rt/lidar_points");
  EXPECT_EQ(dds_topic_name("tf"), "rt/tf");
  EXPECT_EQ(dds_topic_name("/ns/sub/x_1"), "rt/ns/sub/x_1");
  for (const char* bad : {"", "/", "/a//b", "/a/", "/1abc", "/a-b", "/a b"}) EXPECT_THROW(dds_topic_name(bad), std::invalid_argument) << bad;
  EXPECT_EQ(transport::ros_topic_name("rt/map"), "/map");
  EXPECT_EQ(transport::ros_topic_name("ros_discovery_info"), std::nullopt);
  EXPECT_EQ(transport::dds_type_name("sensor_msgs/msg/PointCloud2"), "sensor_msgs::msg::dds_::PointCloud2_");
  EXPECT_EQ(transport::ros_type_name("tf2_msgs::msg::dds_::TFMessage_"), "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(transport::ros_type_name("MyType"), std::nullopt);
  EXPECT_EQ(transport::dds_type_name("nope"), std::nullopt);
}

template <class PubSub, class Message>
std::vector<std::uint8_t> cdr(const Message& m) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<Message*>(&m))());
  EXPECT_TRUE(type.serialize(const_cast<Message*>(&m), &payload));
  return {payload.data, payload.data + payload.length};
}

// The docs' example, byte for byte: encapsulation 00 01 00 00 (CDR little endian), then the fields.
TEST(Cdr, HeaderMatchesTheHandComputedBytes) {
  std_msgs::msg::Header h;
  h.stamp().sec(1);
  h.stamp().nanosec(2);
  h.frame_id("map");
  const std::vector<std::uint8_t> want = {0x00, 0x01, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00,
                                          0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x6d, 0x61, 0x70, 0x00};
  EXPECT_EQ((cdr<std_msgs::msg::HeaderPubSubType>(h)), want);
  std_msgs::msg::HeaderPubSubType type;
  EXPECT_EQ(type.getName(), std::string("std_msgs::msg::dds_::Header_"));
  EXPECT_FALSE(type.m_isGetKeyDefined);  // ROS 2 topics are keyless
}

// Autoware's differential map request as rmw_fastrtps sends it on rq/<service>Request: its ROS 2
// type name, and the area's three floats then the cached ids' sequence of strings.
TEST(Cdr, DifferentialMapRequestLayout) {
  autoware_map_msgs::srv::GetDifferentialPointCloudMap_Request m;
  m.area().center_x(1.0f);
  m.area().center_y(-2.0f);
  m.area().radius(150.0f);
  m.cached_ids({"a"});
  const std::vector<std::uint8_t> want = {0x00, 0x01, 0x00, 0x00,  // CDR little endian
                                          0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0xc0, 0x00, 0x00, 0x16, 0x43,
                                          0x01, 0x00, 0x00, 0x00,  // one id
                                          0x02, 0x00, 0x00, 0x00, 0x61, 0x00};
  EXPECT_EQ((cdr<autoware_map_msgs::srv::GetDifferentialPointCloudMap_RequestPubSubType>(m)), want);
  autoware_map_msgs::srv::GetDifferentialPointCloudMap_RequestPubSubType type;
  EXPECT_EQ(type.getName(), std::string("autoware_map_msgs::srv::dds_::GetDifferentialPointCloudMap_Request_"));
}

// sensor_msgs/LaserScan as ROS 2 lays it out: the header, seven floats, then ranges and intensities
// as sequences (a uint32 count, then the floats); and the core scan it converts to and from.
TEST(Cdr, LaserScanLayoutAndConversion) {
  LaserScan s;
  s.stamp = 1.5;
  s.angle_min = -1.0f, s.angle_max = 1.0f, s.angle_increment = 1.0f;
  s.time_increment = 0.25f, s.scan_time = 0.5f, s.range_min = 0.5f, s.range_max = 2.0f;
  s.ranges = {1.0f, 2.0f, 0.5f};
  s.intensities = {};
  const sensor_msgs::msg::LaserScan m = transport::to_laser_scan_message(s, "a");
  const std::vector<std::uint8_t> want = {
      0x00, 0x01, 0x00, 0x00,                          // CDR little endian
      0x01, 0x00, 0x00, 0x00, 0x00, 0x65, 0xcd, 0x1d,  // stamp 1 s 500,000,000 ns
      0x02, 0x00, 0x00, 0x00, 0x61, 0x00, 0x00, 0x00,  // "a", padded to 4
      0x00, 0x00, 0x80, 0xbf, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x80, 0x3f,  // angles -1, 1, 1
      0x00, 0x00, 0x80, 0x3e, 0x00, 0x00, 0x00, 0x3f,  // time_increment 0.25, scan_time 0.5
      0x00, 0x00, 0x00, 0x3f, 0x00, 0x00, 0x00, 0x40,  // range_min 0.5, range_max 2
      0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x3f,  // ranges
      0x00, 0x00, 0x00, 0x00};                         // no intensities
  EXPECT_EQ((cdr<sensor_msgs::msg::LaserScanPubSubType>(m)), want);
  const LaserScan back = transport::to_laser_scan(m);
  EXPECT_EQ(back.stamp, 1.5);
  EXPECT_EQ(back.ranges, s.ranges);
  EXPECT_EQ(back.angle_increment, 1.0f);
  EXPECT_EQ(back.range_max, 2.0f);
  EXPECT_EQ(laser_scan_layout_error(back), "");
}

// PoseWithCovarianceStamped: after the header string, doubles align to 8 from the start of the data.
TEST(Cdr, PoseWithCovarianceStampedLayout) {
  geometry_msgs::msg::PoseWithCovarianceStamped m;
  m.header().frame_id("map");  // 4 + 4 + 4 + 4 ("map\0") = 16 bytes, already 8-aligned
  m.pose().pose().position().x(1.5);
  m.pose().covariance()[35] = 0.25;
  const auto bytes = cdr<geometry_msgs::msg::PoseWithCovarianceStampedPubSubType>(m);
  ASSERT_EQ(bytes.size(), 4u + 16u + 7 * 8u + 36 * 8u);
  double x, c35;
  std::memcpy(&x, &bytes[4 + 16], 8);
  std::memcpy(&c35, &bytes[bytes.size() - 8], 8);
  EXPECT_EQ(x, 1.5);
  EXPECT_EQ(c35, 0.25);
  geometry_msgs::msg::PoseWithCovarianceStampedPubSubType type;
  EXPECT_EQ(type.getName(), std::string("geometry_msgs::msg::dds_::PoseWithCovarianceStamped_"));
}

sensor_msgs::msg::PointField field(const char* name, std::uint32_t offset, std::uint8_t datatype, std::uint32_t count = 1) {
  sensor_msgs::msg::PointField f;
  f.name(name), f.offset(offset), f.datatype(datatype), f.count(count);
  return f;
}

// velodyne_pointcloud's layout: x y z, 4 bytes of padding, intensity, ring, time; point_step 32.
sensor_msgs::msg::PointCloud2 velodyne_like(std::uint32_t width, std::uint32_t height, bool big_endian) {
  sensor_msgs::msg::PointCloud2 m;
  m.width(width), m.height(height), m.point_step(32), m.row_step(32 * width + 8), m.is_bigendian(big_endian);
  m.fields() = {field("x", 0, 7), field("y", 4, 7), field("z", 8, 7), field("intensity", 16, 7), field("ring", 20, 4),
                field("time", 24, 8)};
  m.data().assign(static_cast<std::size_t>(m.row_step()) * height, 0xAB);
  for (std::uint32_t r = 0; r < height; ++r)
    for (std::uint32_t c = 0; c < width; ++c) {
      std::uint8_t* p = m.data().data() + r * m.row_step() + c * 32;
      auto put = [&](std::size_t off, auto v) {
        std::memcpy(p + off, &v, sizeof v);
        if (big_endian) std::reverse(p + off, p + off + sizeof v);
      };
      put(0, float(c)), put(4, float(r)), put(8, float(c + r) * 0.5f), put(16, float(7 * c));
      put(20, std::uint16_t(r)), put(24, double(c) * 1e-5);
    }
  return m;
}

TEST(PointCloud2, ReadsPaddedAndBigEndianLayoutsOfRosDrivers) {
  for (bool big : {false, true}) {
    const auto m = velodyne_like(5, 3, big);
    std::string error;
    const auto cloud = transport::to_point_cloud(m, error);
    ASSERT_TRUE(cloud) << error;
    EXPECT_EQ(cloud->width(), 5u);
    EXPECT_EQ(cloud->height(), 3u);
    const auto x = cloud->column<float>("x"), z = cloud->column<float>("z");
    const auto ring = cloud->column<std::uint16_t>("ring");
    const auto time = cloud->column<double>("time");
    ASSERT_EQ(x.size(), 15u);
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t c = 0; c < 5; ++c) {
        const std::size_t i = r * 5 + c;
        EXPECT_EQ(x[i], float(c));
        EXPECT_EQ(z[i], float(c + r) * 0.5f);
        EXPECT_EQ(ring[i], r);
        EXPECT_EQ(time[i], double(c) * 1e-5);
      }
  }
}

// The layouts other ROS drivers publish (field names, types and offsets as they declare them),
// including livox's packed 26-byte points with an unaligned float64.
TEST(PointCloud2, ReadsOusterNebulaAndLivoxLayouts) {
  struct F {
    const char* name;
    std::uint32_t offset;
    std::uint8_t datatype;
  };
  struct Layout {
    const char* driver;
    std::uint32_t point_step;
    std::vector<F> fields;
  };
  const Layout layouts[] = {
      {"ouster-ros", 48, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 16, 7}, {"t", 20, 6},
                          {"reflectivity", 24, 4}, {"ring", 26, 4}, {"ambient", 28, 4}, {"range", 32, 6}}},
      {"nebula", 32, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 12, 2}, {"return_type", 13, 2},
                      {"channel", 14, 4}, {"azimuth", 16, 7}, {"elevation", 20, 7}, {"distance", 24, 7},
                      {"time_stamp", 28, 6}}},
      {"livox", 26, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 12, 7}, {"tag", 16, 2}, {"line", 17, 2},
                     {"timestamp", 18, 8}}},
  };
  for (const Layout& l : layouts) {
    sensor_msgs::msg::PointCloud2 m;
    const std::uint32_t n = 10;
    m.width(n), m.height(1), m.point_step(l.point_step), m.row_step(l.point_step * n);
    for (const F& f : l.fields) m.fields().push_back(field(f.name, f.offset, f.datatype));
    m.data().assign(static_cast<std::size_t>(l.point_step) * n, 0);
    // Each field of point p holds p + its index, in its own type.
    for (std::uint32_t p = 0; p < n; ++p)
      for (std::size_t k = 0; k < l.fields.size(); ++k) {
        const F& f = l.fields[k];
        visit_scalar_type(*transport::scalar_type_of_datatype(f.datatype), [&](auto zero) {
          const auto v = static_cast<decltype(zero)>(p + k);
          std::memcpy(m.data().data() + p * l.point_step + f.offset, &v, sizeof v);
        });
      }
    std::string error;
    const auto cloud = transport::to_point_cloud(m, error);
    ASSERT_TRUE(cloud) << l.driver << ": " << error;
    ASSERT_EQ(cloud->fields().size(), l.fields.size()) << l.driver;
    for (std::size_t k = 0; k < l.fields.size(); ++k) {
      const auto values = column_as_double(*cloud, l.fields[k].name);
      for (std::uint32_t p = 0; p < n; ++p) EXPECT_EQ(values[p], double(p + k)) << l.driver << " " << l.fields[k].name;
    }
  }
}

TEST(PointCloud2, RoundTripOfEveryFieldType) {
  PointCloud cloud = testing::make_all_types_cloud(7, 3, 5, true);
  // PointCloud2 has no 64-bit integers: they are refused by name.
  if (cloud.has_field("i64") || cloud.has_field("u64")) {
    std_msgs::msg::Header h;
    EXPECT_THROW(transport::to_point_cloud2(cloud, h), std::invalid_argument);
  }
  std::vector<Field> fields;
  for (const Field& f : cloud.fields())
    if (transport::point_field_datatype(f.type) != 0) fields.push_back(f);
  PointCloud kept(fields, cloud.width(), cloud.height());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto src = cloud.column_bytes(static_cast<std::size_t>(cloud.field_index(fields[i].name)));
    std::memcpy(kept.column_bytes(i).data(), src.data(), src.size());
  }
  std_msgs::msg::Header h;
  h.frame_id("velodyne");
  const auto m = transport::to_point_cloud2(kept, h);
  EXPECT_FALSE(m.is_dense());  // with_non_finite
  EXPECT_EQ(m.row_step(), m.point_step() * 7);
  std::string error;
  const auto back = transport::to_point_cloud(m, error);
  ASSERT_TRUE(back) << error;
  ASSERT_EQ(back->fields(), kept.fields());
  EXPECT_EQ(back->height(), 3u);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::span<const std::byte> a = kept.column_bytes(i), b = back->column_bytes(i);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size())) << fields[i].name;
  }
}

TEST(PointCloud2, MalformedMessagesAreRejectedWithTheReason) {
  struct Case {
    const char* why;
    std::function<void(sensor_msgs::msg::PointCloud2&)> mutate;
  };
  const Case cases[] = {
      {"data is shorter than row_step * height", [](auto& m) { m.data().resize(m.data().size() - 1); }},
      {"row_step is shorter than width * point_step", [](auto& m) { m.row_step(31 * m.width()); }},
      {"field 'time' ends at byte 40, past point_step", [](auto& m) { m.fields()[5].offset(32); }},
      {"field 'ring' has unknown datatype 9", [](auto& m) { m.fields()[4].datatype(9); }},
      {"field 'x' appears twice", [](auto& m) { m.fields()[1].name("x"); }},
      {"point_step is 0", [](auto& m) { m.point_step(0); }},
      {"field 'intensity' ends at byte 4294967311", [](auto& m) { m.fields()[3].offset(0xFFFFFFFF); m.fields()[3].count(4); }},
      // Found by fuzz_ros_messages: fields over the same bytes, many of which would unpack a small
      // message into gigabytes.
      {"the fields take more than point_step bytes a point (they overlap)", [](auto& m) {
         auto alias = m.fields()[5];  // 26 of 32 bytes taken; time's 8 again make 34
         alias.name("time_again");
         m.fields().push_back(alias);
       }},
  };
  for (const Case& c : cases) {
    auto m = velodyne_like(4, 2, false);
    c.mutate(m);
    std::string error;
    EXPECT_FALSE(transport::to_point_cloud(m, error)) << c.why;
    EXPECT_NE(error.find(c.why), std::string::npos) << error;
  }
  sensor_msgs::msg::PointCloud2 empty;  // an empty cloud is a valid, empty cloud
  std::string error;
  const auto cloud = transport::to_point_cloud(empty, error);
  ASSERT_TRUE(cloud) << error;
  EXPECT_TRUE(cloud->empty());
  // Found by fuzz_ros_messages: no points in 4e9 rows of width 0 is empty at once (it walked the
  // rows: minutes).
  auto tall = velodyne_like(4, 2, false);
  tall.width(0), tall.height(0xFFFFFFFF), tall.data().clear();
  const auto none = transport::to_point_cloud(tall, error);
  ASSERT_TRUE(none) << error;
  EXPECT_TRUE(none->empty());
}

TEST(Geometry, PosesTimesAndCovariances) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(1, -2, 3.5);
  const auto back = transport::to_isometry(transport::to_pose(p));
  EXPECT_TRUE(back.isApprox(p, 1e-12));
  EXPECT_TRUE(transport::to_isometry(transport::to_transform(p)).isApprox(p, 1e-12));
  geometry_msgs::msg::Pose unset;  // all zeros, as an unfilled message arrives
  EXPECT_TRUE(transport::to_isometry(unset).isApprox(Eigen::Isometry3d::Identity()));

  EXPECT_EQ(transport::to_nanoseconds(transport::to_time(1'700'000'000'123'456'789)), 1'700'000'000'123'456'789);
  const auto neg = transport::to_time(-1);
  EXPECT_EQ(neg.sec(), -1);
  EXPECT_EQ(neg.nanosec(), 999'999'999u);

  Eigen::Matrix<double, 6, 6> c;
  for (int i = 0; i < 36; ++i) c(i / 6, i % 6) = i;
  const auto flat = transport::to_covariance(c);
  EXPECT_EQ(flat[1], 1.0);   // row-major: (0, 1)
  EXPECT_EQ(flat[6], 6.0);   // (1, 0)
  EXPECT_EQ(transport::to_matrix(flat), c);
  const auto t = transport::to_transform_stamped(p, 5'000'000'001, "map", "base_link");
  EXPECT_EQ(t.header().frame_id(), "map");
  EXPECT_EQ(t.child_frame_id(), "base_link");
  EXPECT_EQ(t.header().stamp().sec(), 5);
  EXPECT_EQ(t.header().stamp().nanosec(), 1u);
}

}  // namespace
}  // namespace ndtloc
