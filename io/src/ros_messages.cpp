#include "ndtloc/io/ros_messages.hpp"

#include <algorithm>
#include <cstring>

namespace ndtloc::io::msg {
namespace {

// One message's bytes in ROS 1 serialization or CDR (XCDR1 as ROS 2 writes it: a 4-byte
// encapsulation header, then primitives aligned to their size from the end of that header).
class Wire {
 public:
  Wire(std::span<const std::byte> bytes, MessageEncoding encoding, const char* type) : bytes_(bytes), type_(type) {
    if (encoding == MessageEncoding::Cdr) {
      cdr_ = true;
      if (bytes.size() < 4) fail("encapsulation header", "needs 4 bytes, " + std::to_string(bytes.size()) + " in the message");
      const auto kind = static_cast<std::uint8_t>(bytes[1]);
      if (bytes[0] != std::byte{0} || kind > 1)
        fail("encapsulation header", "not plain CDR (identifier " + std::to_string(static_cast<int>(bytes[0])) + "," + std::to_string(kind) + ")");
      swap_ = kind == 0;  // CDR_BE
      pos_ = origin_ = 4;
    } else if (encoding != MessageEncoding::Ros1) {
      fail("encoding", "neither ROS 1 nor CDR");
    }
  }

  template <class T>
  T get(const char* field) {
    if (cdr_) align(sizeof(T));
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    if (swap_ && sizeof(T) > 1) {
      auto* b = reinterpret_cast<std::byte*>(&v);
      std::reverse(b, b + sizeof(T));
    }
    pos_ += sizeof(T);
    return v;
  }
  template <std::size_t N>
  std::array<double, N> doubles(const char* field) {
    std::array<double, N> a;
    for (double& d : a) d = get<double>(field);
    return a;
  }
  std::span<const std::byte> bytes(std::size_t n, const char* field) {
    need(n, field);
    const auto s = bytes_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::uint32_t length(const char* field, std::size_t element_bytes) {
    const auto n = get<std::uint32_t>(field);
    // A count that the remaining bytes cannot hold is refused before anything is allocated for it.
    if (element_bytes > 0 && std::uint64_t{n} * element_bytes > remaining())
      fail(field, std::to_string(n) + " elements of at least " + std::to_string(element_bytes) + " bytes, " + std::to_string(remaining()) + " bytes left");
    return n;
  }
  std::string string(const char* field) {
    const auto n = get<std::uint32_t>(field);
    const auto s = bytes(n, field);
    std::size_t len = s.size();
    if (cdr_) {  // the length counts a terminating NUL
      if (len == 0 || s[len - 1] != std::byte{0}) fail(field, "a CDR string without its terminating NUL");
      --len;
    }
    return {reinterpret_cast<const char*>(s.data()), len};
  }
  std::int64_t time(const char* field) {
    const std::int64_t sec = cdr_ ? std::int64_t{get<std::int32_t>(field)} : std::int64_t{get<std::uint32_t>(field)};
    const std::uint32_t nsec = get<std::uint32_t>(field);
    return sec * 1000000000 + nsec;
  }
  Header header() {
    Header h;
    if (!cdr_) get<std::uint32_t>("header.seq");
    h.stamp_ns = time("header.stamp");
    h.frame_id = string("header.frame_id");
    return h;
  }
  Eigen::Vector3d vector3(const char* field) {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = get<double>(field);
    return v;
  }
  Eigen::Quaterniond quaternion(const char* field) {
    const double x = get<double>(field), y = get<double>(field), z = get<double>(field), w = get<double>(field);
    return Eigen::Quaterniond(w, x, y, z);
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  // Trailing bytes are allowed (CDR pads to 4), but not more than padding.
  void finish() const {
    if (remaining() > (cdr_ ? 3u : 0u)) fail("end", std::to_string(remaining()) + " bytes left over after the message");
  }

  [[noreturn]] void fail(const char* field, const std::string& why) const {
    throw MessageError(std::string(type_) + ": field '" + field + "' at byte " + std::to_string(pos_) + ": " + why);
  }

 private:
  void align(std::size_t n) {
    const std::size_t rel = pos_ - origin_, pad = (n - rel % n) % n;
    pos_ = std::min(bytes_.size(), pos_ + pad);
  }
  void need(std::size_t n, const char* field) const {
    if (n > remaining()) fail(field, "needs " + std::to_string(n) + " bytes, " + std::to_string(remaining()) + " left");
  }
  std::span<const std::byte> bytes_;
  const char* type_;
  bool cdr_ = false, swap_ = false;
  std::size_t pos_ = 0, origin_ = 0;
};

PoseWithCovariance pose_with_covariance(Wire& w) {
  PoseWithCovariance p;
  p.position = w.vector3("pose.position");
  p.orientation = w.quaternion("pose.orientation");
  p.covariance = w.doubles<36>("pose.covariance");
  return p;
}
TwistWithCovariance twist_with_covariance(Wire& w) {
  TwistWithCovariance t;
  t.linear = w.vector3("twist.linear");
  t.angular = w.vector3("twist.angular");
  t.covariance = w.doubles<36>("twist.covariance");
  return t;
}

struct Name {
  Type type;
  std::string_view ros2;
};
constexpr Name kNames[] = {
    {Type::PointCloud2, "sensor_msgs/msg/PointCloud2"},
    {Type::Imu, "sensor_msgs/msg/Imu"},
    {Type::NavSatFix, "sensor_msgs/msg/NavSatFix"},
    {Type::Odometry, "nav_msgs/msg/Odometry"},
    {Type::PoseWithCovarianceStamped, "geometry_msgs/msg/PoseWithCovarianceStamped"},
    {Type::TwistWithCovarianceStamped, "geometry_msgs/msg/TwistWithCovarianceStamped"},
    {Type::TFMessage, "tf2_msgs/msg/TFMessage"},
    {Type::VelodyneScan, "velodyne_msgs/msg/VelodyneScan"},
    {Type::OusterPacket, "ouster_sensor_msgs/msg/PacketMsg"},
};

}  // namespace

Type type_of(std::string_view name) {
  if (name == "ouster_ros/PacketMsg" || name == "ouster_ros/msg/PacketMsg") return Type::OusterPacket;
  for (const Name& n : kNames) {
    if (name == n.ros2) return n.type;
    // ROS 1: the same without "/msg".
    const auto slash = n.ros2.find("/msg/");
    if (name.size() + 4 == n.ros2.size() && name.substr(0, slash) == n.ros2.substr(0, slash) &&
        name.substr(slash) == n.ros2.substr(slash + 4))
      return n.type;
  }
  return Type::Unknown;
}

std::string_view ros2_name(Type type) {
  for (const Name& n : kNames)
    if (n.type == type) return n.ros2;
  return {};
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, PointCloud2& out) {
  Wire w(bytes, encoding, "sensor_msgs/PointCloud2");
  out.header = w.header();
  PackedCloud& c = out.layout;
  c.height = w.get<std::uint32_t>("height");
  c.width = w.get<std::uint32_t>("width");
  out.fields.resize(w.length("fields", 4 + 4 + 1 + 4));
  for (PackedField& f : out.fields) {
    f.name = w.string("fields.name");
    f.offset = w.get<std::uint32_t>("fields.offset");
    f.datatype = w.get<std::uint8_t>("fields.datatype");
    f.count = w.get<std::uint32_t>("fields.count");
  }
  c.big_endian = w.get<std::uint8_t>("is_bigendian") != 0;
  c.point_step = w.get<std::uint32_t>("point_step");
  c.row_step = w.get<std::uint32_t>("row_step");
  c.data = w.bytes(w.length("data", 1), "data");
  w.get<std::uint8_t>("is_dense");
  w.finish();
  c.fields = out.fields;
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, Imu& out) {
  Wire w(bytes, encoding, "sensor_msgs/Imu");
  out.header = w.header();
  out.orientation = w.quaternion("orientation");
  out.orientation_covariance = w.doubles<9>("orientation_covariance");
  out.angular_velocity = w.vector3("angular_velocity");
  out.angular_velocity_covariance = w.doubles<9>("angular_velocity_covariance");
  out.linear_acceleration = w.vector3("linear_acceleration");
  out.linear_acceleration_covariance = w.doubles<9>("linear_acceleration_covariance");
  w.finish();
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, NavSatFix& out) {
  Wire w(bytes, encoding, "sensor_msgs/NavSatFix");
  out.header = w.header();
  out.status = w.get<std::int8_t>("status.status");
  out.service = w.get<std::uint16_t>("status.service");
  out.latitude = w.get<double>("latitude");
  out.longitude = w.get<double>("longitude");
  out.altitude = w.get<double>("altitude");
  out.position_covariance = w.doubles<9>("position_covariance");
  out.position_covariance_type = w.get<std::uint8_t>("position_covariance_type");
  w.finish();
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, Odometry& out) {
  Wire w(bytes, encoding, "nav_msgs/Odometry");
  out.header = w.header();
  out.child_frame_id = w.string("child_frame_id");
  out.pose = pose_with_covariance(w);
  out.twist = twist_with_covariance(w);
  w.finish();
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, PoseWithCovarianceStamped& out) {
  Wire w(bytes, encoding, "geometry_msgs/PoseWithCovarianceStamped");
  out.header = w.header();
  out.pose = pose_with_covariance(w);
  w.finish();
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, TwistWithCovarianceStamped& out) {
  Wire w(bytes, encoding, "geometry_msgs/TwistWithCovarianceStamped");
  out.header = w.header();
  out.twist = twist_with_covariance(w);
  w.finish();
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, TFMessage& out) {
  Wire w(bytes, encoding, "tf2_msgs/TFMessage");
  out.transforms.resize(w.length("transforms", 4 + 4 + 4 + 4 + 7 * 8));
  for (TransformStamped& t : out.transforms) {
    t.header = w.header();
    t.child_frame_id = w.string("transforms.child_frame_id");
    t.translation = w.vector3("transforms.transform.translation");
    t.rotation = w.quaternion("transforms.transform.rotation");
  }
  w.finish();
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, VelodyneScan& out) {
  constexpr std::size_t kPacketBytes = 1206;
  Wire w(bytes, encoding, "velodyne_msgs/VelodyneScan");
  out.header = w.header();
  out.packets.resize(w.length("packets", 8 + kPacketBytes));
  for (VelodyneScan::Packet& p : out.packets) {
    p.stamp_ns = w.time("packets.stamp");
    p.data = w.bytes(kPacketBytes, "packets.data");
  }
  w.finish();
}

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, OusterPacket& out) {
  Wire w(bytes, encoding, "ouster_sensor_msgs/PacketMsg");
  out.buf = w.bytes(w.length("buf", 1), "buf");
  w.finish();
}

}  // namespace ndtloc::io::msg
