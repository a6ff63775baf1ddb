// The ROS message types ndtloc reads out of and writes into recordings, in either wire format they are
// recorded in: ROS 1 serialization (bags) or CDR (rosbag2, MCAP with the ROS 2 profile). One decoder
// per type serves both; the formats differ only in alignment, string terminators, the Header's seq
// and the width of a time's seconds. Byte arrays (a cloud's data, a packet) point into the message.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/laser_scan.hpp"
#include "ndtloc/core/packed_cloud.hpp"
#include "ndtloc/io/bag.hpp"

namespace ndtloc::io::msg {

// Names the type, the field and the byte offset in the message, and what is wrong.
struct MessageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Type : std::uint8_t {
  Unknown, PointCloud2, Imu, NavSatFix, Odometry, PoseWithCovarianceStamped, TwistWithCovarianceStamped,
  TFMessage, VelodyneScan, OusterPacket, LaserScan,
};
// The type of a recorded type name, ROS 1 ("sensor_msgs/Imu") or ROS 2 ("sensor_msgs/msg/Imu").
Type type_of(std::string_view name);
std::string_view ros2_name(Type type);  // "sensor_msgs/msg/Imu"; "" for Unknown
// The type's ROS 2 definition with the types it uses, as MCAP's ros2msg schemas hold it.
// "" for a type ndtloc has no definition of. By name, it also knows std_msgs/String,
// rosgraph_msgs/Clock and diagnostic_msgs/DiagnosticArray (what `bag record` may meet on our graph).
std::string ros2msg_definition(Type type);
std::string ros2msg_definition(std::string_view ros2_type);

struct Header {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
};

using Covariance3 = std::array<double, 9>;
using Covariance6 = std::array<double, 36>;

struct Imu {
  Header header;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Covariance3 orientation_covariance{};
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Covariance3 angular_velocity_covariance{};
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
  Covariance3 linear_acceleration_covariance{};
};

struct NavSatFix {
  Header header;
  std::int8_t status = 0;  // -1 no fix, 0 fix, 1 SBAS, 2 GBAS
  std::uint16_t service = 0;
  double latitude = 0, longitude = 0, altitude = 0;
  Covariance3 position_covariance{};
  std::uint8_t position_covariance_type = 0;
};

struct PoseWithCovariance {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Covariance6 covariance{};
};
struct TwistWithCovariance {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
  Covariance6 covariance{};
};

struct Odometry {
  Header header;
  std::string child_frame_id;
  PoseWithCovariance pose;
  TwistWithCovariance twist;
};
struct PoseWithCovarianceStamped {
  Header header;
  PoseWithCovariance pose;
};
struct TwistWithCovarianceStamped {
  Header header;
  TwistWithCovariance twist;
};

struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};
struct TFMessage {
  std::vector<TransformStamped> transforms;
};

struct PointCloud2 {
  Header header;
  std::vector<PackedField> fields;
  PackedCloud layout;  // its `fields` and `data` point into this message and the recorded bytes
  bool is_dense = false;
};

// sensor_msgs/LaserScan: a planar scanner's sweep (core's LaserScan; its stamp is the header's).
struct LaserScan {
  Header header;
  ndtloc::LaserScan scan;
};

// velodyne_msgs/VelodyneScan: the 1206-byte UDP payloads of one rotation, as velodyne_driver and nebula record them.
struct VelodyneScan {
  Header header;
  struct Packet {
    std::int64_t stamp_ns = 0;
    std::span<const std::byte> data;  // 1206 bytes
  };
  std::vector<Packet> packets;
};

// ouster_sensor_msgs/msg/PacketMsg (ouster_ros/PacketMsg in ROS 1): one UDP payload, lidar or IMU.
struct OusterPacket {
  std::span<const std::byte> buf;
};

// Each throws MessageError when the bytes do not hold a whole message of the type.
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, PointCloud2& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, Imu& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, NavSatFix& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, Odometry& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, PoseWithCovarianceStamped& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, TwistWithCovarianceStamped& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, TFMessage& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, VelodyneScan& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, OusterPacket& out);
void decode(std::span<const std::byte> bytes, MessageEncoding encoding, LaserScan& out);

// The message in either wire format (CDR: little-endian, with its encapsulation header); `out` is
// overwritten. A span field must point to bytes that outlive the call.
void encode(const PointCloud2& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const Imu& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const NavSatFix& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const Odometry& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const PoseWithCovarianceStamped& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const TwistWithCovarianceStamped& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const TFMessage& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const VelodyneScan& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const OusterPacket& m, MessageEncoding encoding, std::vector<std::byte>& out);
void encode(const LaserScan& m, MessageEncoding encoding, std::vector<std::byte>& out);

// A message of a known type re-serialized from one wire format to the other (ROS 1 -> CDR for
// `bag convert`). Throws MessageError for a malformed message or an Unknown type.
void transcode(Type type, std::span<const std::byte> in, MessageEncoding from, MessageEncoding to, std::vector<std::byte>& out);

template <class M>
M decode_as(std::span<const std::byte> bytes, MessageEncoding encoding) {
  M m;
  decode(bytes, encoding, m);
  return m;
}

}  // namespace ndtloc::io::msg
