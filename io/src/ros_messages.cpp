#include "ndtloc/io/ros_messages.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>

namespace ndtloc::io::msg {
namespace {

// The two wire formats: ROS 1 serialization (packed little-endian, strings without terminator, a
// Header with seq, times of u32 seconds) and CDR (XCDR1 as ROS 2 writes it: a 4-byte encapsulation
// header, then primitives aligned to their size from its end, strings counting a NUL, int32 seconds).
// Reader and Writer offer the same calls, so each type's field list (walk() below) is written once.
class Reader {
 public:
  Reader(std::span<const std::byte> bytes, MessageEncoding encoding, const char* type) : bytes_(bytes), type_(type) {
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
  void value(const char* field, T& v) {
    if (cdr_) align(sizeof(T));
    need(sizeof(T), field);
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    if (swap_ && sizeof(T) > 1) {
      auto* b = reinterpret_cast<std::byte*>(&v);
      std::reverse(b, b + sizeof(T));
    }
    pos_ += sizeof(T);
  }
  void value(const char* field, bool& b) {  // a byte; any non-zero value is true
    std::uint8_t v;
    value(field, v);
    b = v != 0;
  }
  template <std::size_t N>
  void doubles(const char* field, std::array<double, N>& a) {
    for (double& d : a) value(field, d);
  }
  void fixed_bytes(const char* field, std::span<const std::byte>& out, std::size_t n) {
    need(n, field);
    out = bytes_.subspan(pos_, n);
    pos_ += n;
  }
  void byte_sequence(const char* field, std::span<const std::byte>& out) { fixed_bytes(field, out, length(field, 1)); }
  template <class E, class F>
  void sequence(const char* field, std::vector<E>& v, std::size_t min_element_bytes, F&& each) {
    v.resize(length(field, min_element_bytes));
    for (E& e : v) each(e);
  }
  void string(const char* field, std::string& out) {
    std::span<const std::byte> s;
    fixed_bytes(field, s, length(field, 0));
    std::size_t len = s.size();
    if (cdr_) {
      if (len == 0 || s[len - 1] != std::byte{0}) fail(field, "a CDR string without its terminating NUL");
      --len;
    }
    out.assign(reinterpret_cast<const char*>(s.data()), len);
  }
  void time(const char* field, std::int64_t& ns) {
    std::int64_t sec;
    if (cdr_) {
      std::int32_t s;
      value(field, s);
      sec = s;
    } else {
      std::uint32_t s;
      value(field, s);
      sec = s;
    }
    std::uint32_t nsec;
    value(field, nsec);
    ns = sec * 1000000000 + nsec;
  }
  void header(Header& h) {
    if (!cdr_) {
      std::uint32_t seq;
      value("header.seq", seq);
    }
    time("header.stamp", h.stamp_ns);
    string("header.frame_id", h.frame_id);
  }
  void vector3(const char* field, Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) value(field, v[k]);
  }
  void quaternion(const char* field, Eigen::Quaterniond& q) {
    value(field, q.x());
    value(field, q.y());
    value(field, q.z());
    value(field, q.w());
  }
  // Trailing bytes are allowed (CDR pads to 4), but not more than padding.
  void finish() const {
    const std::size_t left = bytes_.size() - pos_;
    if (left > (cdr_ ? 3u : 0u)) fail("end", std::to_string(left) + " bytes left over after the message");
  }

 private:
  std::uint32_t length(const char* field, std::size_t element_bytes) {
    std::uint32_t n;
    value(field, n);
    // A count that the remaining bytes cannot hold is refused before anything is allocated for it.
    const std::size_t left = bytes_.size() - pos_;
    if (element_bytes > 0 && std::uint64_t{n} * element_bytes > left)
      fail(field, std::to_string(n) + " elements of at least " + std::to_string(element_bytes) + " bytes, " + std::to_string(left) + " bytes left");
    return n;
  }
  [[noreturn]] void fail(const char* field, const std::string& why) const {
    throw MessageError(std::string(type_) + ": field '" + field + "' at byte " + std::to_string(pos_) + ": " + why);
  }
  void align(std::size_t n) { pos_ = std::min(bytes_.size(), pos_ + (n - (pos_ - origin_) % n) % n); }
  void need(std::size_t n, const char* field) const {
    if (n > bytes_.size() - pos_) fail(field, "needs " + std::to_string(n) + " bytes, " + std::to_string(bytes_.size() - pos_) + " left");
  }
  std::span<const std::byte> bytes_;
  const char* type_;
  bool cdr_ = false, swap_ = false;
  std::size_t pos_ = 0, origin_ = 0;
};

class Writer {
 public:
  Writer(MessageEncoding encoding, std::vector<std::byte>& out) : out_(out) {
    out_.clear();
    if (encoding == MessageEncoding::Cdr) {
      cdr_ = true;
      out_.insert(out_.end(), {std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}});  // CDR_LE
    } else if (encoding != MessageEncoding::Ros1) {
      throw MessageError("encode: neither ROS 1 nor CDR");
    }
  }
  template <class T>
  void value(const char*, const T& v) {
    if (cdr_) out_.resize(out_.size() + (sizeof(T) - (out_.size() - 4) % sizeof(T)) % sizeof(T), std::byte{0});
    const auto* b = reinterpret_cast<const std::byte*>(&v);
    out_.insert(out_.end(), b, b + sizeof(T));
  }
  void value(const char* field, const bool& b) { value(field, static_cast<std::uint8_t>(b ? 1 : 0)); }
  template <std::size_t N>
  void doubles(const char* field, const std::array<double, N>& a) {
    for (double d : a) value(field, d);
  }
  void fixed_bytes(const char* field, std::span<const std::byte> b, std::size_t n) {
    if (b.size() != n) throw MessageError(std::string("encode: field '") + field + "' must have " + std::to_string(n) + " bytes");
    out_.insert(out_.end(), b.begin(), b.end());
  }
  void byte_sequence(const char* field, std::span<const std::byte> b) {
    value(field, static_cast<std::uint32_t>(b.size()));
    out_.insert(out_.end(), b.begin(), b.end());
  }
  template <class E, class F>
  void sequence(const char* field, const std::vector<E>& v, std::size_t, F&& each) {
    value(field, static_cast<std::uint32_t>(v.size()));
    for (const E& e : v) each(e);
  }
  void string(const char* field, const std::string& s) {
    value(field, static_cast<std::uint32_t>(s.size() + (cdr_ ? 1 : 0)));
    const auto* b = reinterpret_cast<const std::byte*>(s.data());
    out_.insert(out_.end(), b, b + s.size());
    if (cdr_) out_.push_back(std::byte{0});
  }
  void time(const char* field, std::int64_t ns) {
    const std::int64_t sec = ns >= 0 ? ns / 1000000000 : -((-ns + 999999999) / 1000000000);
    const auto nsec = static_cast<std::uint32_t>(ns - sec * 1000000000);
    if (cdr_) value(field, static_cast<std::int32_t>(sec));
    else value(field, static_cast<std::uint32_t>(sec));
    value(field, nsec);
  }
  void header(const Header& h) {
    if (!cdr_) value("header.seq", std::uint32_t{0});
    time("header.stamp", h.stamp_ns);
    string("header.frame_id", h.frame_id);
  }
  void vector3(const char* field, const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) value(field, v[k]);
  }
  void quaternion(const char* field, const Eigen::Quaterniond& q) {
    value(field, q.x());
    value(field, q.y());
    value(field, q.z());
    value(field, q.w());
  }
  void finish() const {}

 private:
  std::vector<std::byte>& out_;
  bool cdr_ = false;
};

// Each type's fields in wire order, for Reader (M non-const) and Writer (M const) alike.
template <class W, class P>
void walk_pose(W& w, P& p) {
  w.vector3("pose.position", p.position);
  w.quaternion("pose.orientation", p.orientation);
  w.doubles("pose.covariance", p.covariance);
}
template <class W, class T>
void walk_twist(W& w, T& t) {
  w.vector3("twist.linear", t.linear);
  w.vector3("twist.angular", t.angular);
  w.doubles("twist.covariance", t.covariance);
}

template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, PointCloud2>
void walk(W& w, M& m) {
  w.header(m.header);
  w.value("height", m.layout.height);
  w.value("width", m.layout.width);
  w.sequence("fields", m.fields, 4 + 4 + 1 + 4, [&](auto& f) {
    w.string("fields.name", f.name);
    w.value("fields.offset", f.offset);
    w.value("fields.datatype", f.datatype);
    w.value("fields.count", f.count);
  });
  w.value("is_bigendian", m.layout.big_endian);
  w.value("point_step", m.layout.point_step);
  w.value("row_step", m.layout.row_step);
  w.byte_sequence("data", m.layout.data);
  w.value("is_dense", m.is_dense);
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, Imu>
void walk(W& w, M& m) {
  w.header(m.header);
  w.quaternion("orientation", m.orientation);
  w.doubles("orientation_covariance", m.orientation_covariance);
  w.vector3("angular_velocity", m.angular_velocity);
  w.doubles("angular_velocity_covariance", m.angular_velocity_covariance);
  w.vector3("linear_acceleration", m.linear_acceleration);
  w.doubles("linear_acceleration_covariance", m.linear_acceleration_covariance);
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, NavSatFix>
void walk(W& w, M& m) {
  w.header(m.header);
  w.value("status.status", m.status);
  w.value("status.service", m.service);
  w.value("latitude", m.latitude);
  w.value("longitude", m.longitude);
  w.value("altitude", m.altitude);
  w.doubles("position_covariance", m.position_covariance);
  w.value("position_covariance_type", m.position_covariance_type);
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, Odometry>
void walk(W& w, M& m) {
  w.header(m.header);
  w.string("child_frame_id", m.child_frame_id);
  walk_pose(w, m.pose);
  walk_twist(w, m.twist);
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, PoseWithCovarianceStamped>
void walk(W& w, M& m) {
  w.header(m.header);
  walk_pose(w, m.pose);
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, TwistWithCovarianceStamped>
void walk(W& w, M& m) {
  w.header(m.header);
  walk_twist(w, m.twist);
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, TFMessage>
void walk(W& w, M& m) {
  w.sequence("transforms", m.transforms, 4 + 4 + 4 + 4 + 7 * 8, [&](auto& t) {
    w.header(t.header);
    w.string("transforms.child_frame_id", t.child_frame_id);
    w.vector3("transforms.transform.translation", t.translation);
    w.quaternion("transforms.transform.rotation", t.rotation);
  });
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, VelodyneScan>
void walk(W& w, M& m) {
  constexpr std::size_t kPacketBytes = 1206;
  w.header(m.header);
  w.sequence("packets", m.packets, 8 + kPacketBytes, [&](auto& p) {
    w.time("packets.stamp", p.stamp_ns);
    w.fixed_bytes("packets.data", p.data, kPacketBytes);
  });
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, OusterPacket>
void walk(W& w, M& m) {
  w.byte_sequence("buf", m.buf);
}
template <class W, class M> requires std::is_same_v<std::remove_const_t<M>, LaserScan>
void walk(W& w, M& m) {
  w.header(m.header);
  w.value("angle_min", m.scan.angle_min);
  w.value("angle_max", m.scan.angle_max);
  w.value("angle_increment", m.scan.angle_increment);
  w.value("time_increment", m.scan.time_increment);
  w.value("scan_time", m.scan.scan_time);
  w.value("range_min", m.scan.range_min);
  w.value("range_max", m.scan.range_max);
  w.sequence("ranges", m.scan.ranges, 4, [&](auto& r) { w.value("ranges", r); });
  w.sequence("intensities", m.scan.intensities, 4, [&](auto& i) { w.value("intensities", i); });
}

template <class M>
void decode_with(std::span<const std::byte> bytes, MessageEncoding encoding, M& out, const char* type) {
  Reader r(bytes, encoding, type);
  walk(r, out);
  r.finish();
}
template <class M>
void encode_with(const M& m, MessageEncoding encoding, std::vector<std::byte>& out) {
  Writer w(encoding, out);
  walk(w, m);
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
    {Type::LaserScan, "sensor_msgs/msg/LaserScan"},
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

#define NDTLOC_MESSAGE_CODEC(Type, name)                                                          \
  void decode(std::span<const std::byte> bytes, MessageEncoding encoding, Type& out) {          \
    decode_with(bytes, encoding, out, name);                                                     \
  }                                                                                              \
  void encode(const Type& m, MessageEncoding encoding, std::vector<std::byte>& out) { encode_with(m, encoding, out); }
NDTLOC_MESSAGE_CODEC(Imu, "sensor_msgs/Imu")
NDTLOC_MESSAGE_CODEC(NavSatFix, "sensor_msgs/NavSatFix")
NDTLOC_MESSAGE_CODEC(Odometry, "nav_msgs/Odometry")
NDTLOC_MESSAGE_CODEC(PoseWithCovarianceStamped, "geometry_msgs/PoseWithCovarianceStamped")
NDTLOC_MESSAGE_CODEC(TwistWithCovarianceStamped, "geometry_msgs/TwistWithCovarianceStamped")
NDTLOC_MESSAGE_CODEC(TFMessage, "tf2_msgs/TFMessage")
NDTLOC_MESSAGE_CODEC(VelodyneScan, "velodyne_msgs/VelodyneScan")
NDTLOC_MESSAGE_CODEC(OusterPacket, "ouster_sensor_msgs/PacketMsg")
#undef NDTLOC_MESSAGE_CODEC

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, PointCloud2& out) {
  decode_with(bytes, encoding, out, "sensor_msgs/PointCloud2");
  out.layout.fields = out.fields;
}
void encode(const PointCloud2& m, MessageEncoding encoding, std::vector<std::byte>& out) { encode_with(m, encoding, out); }

void decode(std::span<const std::byte> bytes, MessageEncoding encoding, LaserScan& out) {
  decode_with(bytes, encoding, out, "sensor_msgs/LaserScan");
  out.scan.stamp = static_cast<double>(out.header.stamp_ns) * 1e-9;
}
void encode(const LaserScan& m, MessageEncoding encoding, std::vector<std::byte>& out) { encode_with(m, encoding, out); }

namespace {
template <class M>
void transcode_as(std::span<const std::byte> in, MessageEncoding from, MessageEncoding to, std::vector<std::byte>& out) {
  M m;
  decode(in, from, m);
  encode(m, to, out);
}
}  // namespace

void transcode(Type type, std::span<const std::byte> in, MessageEncoding from, MessageEncoding to, std::vector<std::byte>& out) {
  switch (type) {
    case Type::PointCloud2: return transcode_as<PointCloud2>(in, from, to, out);
    case Type::Imu: return transcode_as<Imu>(in, from, to, out);
    case Type::NavSatFix: return transcode_as<NavSatFix>(in, from, to, out);
    case Type::Odometry: return transcode_as<Odometry>(in, from, to, out);
    case Type::PoseWithCovarianceStamped: return transcode_as<PoseWithCovarianceStamped>(in, from, to, out);
    case Type::TwistWithCovarianceStamped: return transcode_as<TwistWithCovarianceStamped>(in, from, to, out);
    case Type::TFMessage: return transcode_as<TFMessage>(in, from, to, out);
    case Type::VelodyneScan: return transcode_as<VelodyneScan>(in, from, to, out);
    case Type::OusterPacket: return transcode_as<OusterPacket>(in, from, to, out);
    case Type::LaserScan: return transcode_as<LaserScan>(in, from, to, out);
    case Type::Unknown: break;
  }
  throw MessageError("transcode: a type ndtloc does not know");
}

}  // namespace ndtloc::io::msg
