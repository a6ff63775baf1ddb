#include "message_json.hpp"

#include <sstream>

namespace ndtloc::tools {
namespace {

using json = nlohmann::ordered_json;

template <class Container>
json array(const Container& values, const char* type, const JsonOptions& o) {
  if (values.size() > o.max_array)
    return "<sequence type: " + std::string(type) + ", length: " + std::to_string(values.size()) + ">";
  json a = json::array();
  for (const auto& v : values) a.push_back(v);
  return a;
}

template <class Container>
json message_array(const Container& values, const JsonOptions& o) {
  json a = json::array();
  for (const auto& v : values) a.push_back(to_json(v, o));
  return a;
}

}  // namespace

json to_json(const builtin_interfaces::msg::Time& m, const JsonOptions&) {
  return {{"sec", m.sec()}, {"nanosec", m.nanosec()}};
}
json to_json(const std_msgs::msg::Header& m, const JsonOptions& o) {
  return {{"stamp", to_json(m.stamp(), o)}, {"frame_id", m.frame_id()}};
}
json to_json(const std_msgs::msg::String& m, const JsonOptions&) { return {{"data", m.data()}}; }
json to_json(const rosgraph_msgs::msg::Clock& m, const JsonOptions& o) { return {{"clock", to_json(m.clock(), o)}}; }
json to_json(const geometry_msgs::msg::Point& m, const JsonOptions&) {
  return {{"x", m.x()}, {"y", m.y()}, {"z", m.z()}};
}
json to_json(const geometry_msgs::msg::Vector3& m, const JsonOptions&) {
  return {{"x", m.x()}, {"y", m.y()}, {"z", m.z()}};
}
json to_json(const geometry_msgs::msg::Quaternion& m, const JsonOptions&) {
  return {{"x", m.x()}, {"y", m.y()}, {"z", m.z()}, {"w", m.w()}};
}
json to_json(const geometry_msgs::msg::Pose& m, const JsonOptions& o) {
  return {{"position", to_json(m.position(), o)}, {"orientation", to_json(m.orientation(), o)}};
}
json to_json(const geometry_msgs::msg::PoseWithCovariance& m, const JsonOptions& o) {
  return {{"pose", to_json(m.pose(), o)}, {"covariance", array(m.covariance(), "double", o)}};
}
json to_json(const geometry_msgs::msg::PoseWithCovarianceStamped& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)}, {"pose", to_json(m.pose(), o)}};
}
// Twist and Accel have the same fields; so have their covariance and stamped forms but the name.
template <class M> json linear_angular(const M& m, const JsonOptions& o) {
  return {{"linear", to_json(m.linear(), o)}, {"angular", to_json(m.angular(), o)}};
}
json to_json(const geometry_msgs::msg::Twist& m, const JsonOptions& o) { return linear_angular(m, o); }
json to_json(const geometry_msgs::msg::Accel& m, const JsonOptions& o) { return linear_angular(m, o); }
json to_json(const geometry_msgs::msg::TwistWithCovariance& m, const JsonOptions& o) {
  return {{"twist", to_json(m.twist(), o)}, {"covariance", array(m.covariance(), "double", o)}};
}
json to_json(const geometry_msgs::msg::AccelWithCovariance& m, const JsonOptions& o) {
  return {{"accel", to_json(m.accel(), o)}, {"covariance", array(m.covariance(), "double", o)}};
}
json to_json(const geometry_msgs::msg::TwistWithCovarianceStamped& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)}, {"twist", to_json(m.twist(), o)}};
}
json to_json(const geometry_msgs::msg::AccelWithCovarianceStamped& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)}, {"accel", to_json(m.accel(), o)}};
}
json to_json(const geometry_msgs::msg::Transform& m, const JsonOptions& o) {
  return {{"translation", to_json(m.translation(), o)}, {"rotation", to_json(m.rotation(), o)}};
}
json to_json(const geometry_msgs::msg::TransformStamped& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)}, {"child_frame_id", m.child_frame_id()},
          {"transform", to_json(m.transform(), o)}};
}
json to_json(const sensor_msgs::msg::PointField& m, const JsonOptions&) {
  return {{"name", m.name()}, {"offset", m.offset()}, {"datatype", m.datatype()}, {"count", m.count()}};
}
json to_json(const sensor_msgs::msg::PointCloud2& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)},     {"height", m.height()},
          {"width", m.width()},                   {"fields", message_array(m.fields(), o)},
          {"is_bigendian", m.is_bigendian()},     {"point_step", m.point_step()},
          {"row_step", m.row_step()},             {"data", array(m.data(), "uint8", o)},
          {"is_dense", m.is_dense()}};
}
json to_json(const sensor_msgs::msg::Imu& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)},
          {"orientation", to_json(m.orientation(), o)},
          {"orientation_covariance", array(m.orientation_covariance(), "double", o)},
          {"angular_velocity", to_json(m.angular_velocity(), o)},
          {"angular_velocity_covariance", array(m.angular_velocity_covariance(), "double", o)},
          {"linear_acceleration", to_json(m.linear_acceleration(), o)},
          {"linear_acceleration_covariance", array(m.linear_acceleration_covariance(), "double", o)}};
}
json to_json(const sensor_msgs::msg::NavSatStatus& m, const JsonOptions&) {
  return {{"status", m.status()}, {"service", m.service()}};
}
json to_json(const sensor_msgs::msg::NavSatFix& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)},
          {"status", to_json(m.status(), o)},
          {"latitude", m.latitude()},
          {"longitude", m.longitude()},
          {"altitude", m.altitude()},
          {"position_covariance", array(m.position_covariance(), "double", o)},
          {"position_covariance_type", m.position_covariance_type()}};
}
json to_json(const sensor_msgs::msg::LaserScan& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)},
          {"angle_min", m.angle_min()},
          {"angle_max", m.angle_max()},
          {"angle_increment", m.angle_increment()},
          {"time_increment", m.time_increment()},
          {"scan_time", m.scan_time()},
          {"range_min", m.range_min()},
          {"range_max", m.range_max()},
          {"ranges", array(m.ranges(), "float", o)},
          {"intensities", array(m.intensities(), "float", o)}};
}
json to_json(const autoware_map_msgs::msg::AreaInfo& m, const JsonOptions&) {
  return {{"center_x", m.center_x()}, {"center_y", m.center_y()}, {"radius", m.radius()}};
}
json to_json(const autoware_map_msgs::msg::PointCloudMapCellMetaData& m, const JsonOptions&) {
  return {{"min_x", m.min_x()}, {"min_y", m.min_y()}, {"max_x", m.max_x()}, {"max_y", m.max_y()}};
}
json to_json(const autoware_map_msgs::msg::PointCloudMapCellWithID& m, const JsonOptions& o) {
  return {{"cell_id", m.cell_id()}, {"pointcloud", to_json(m.pointcloud(), o)}, {"metadata", to_json(m.metadata(), o)}};
}
json to_json(const autoware_map_msgs::srv::GetPartialPointCloudMap_Request& m, const JsonOptions& o) {
  return {{"area", to_json(m.area(), o)}};
}
json to_json(const autoware_map_msgs::srv::GetPartialPointCloudMap_Response& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)}, {"new_pointcloud_with_ids", message_array(m.new_pointcloud_with_ids(), o)}};
}
json to_json(const autoware_map_msgs::srv::GetDifferentialPointCloudMap_Request& m, const JsonOptions& o) {
  return {{"area", to_json(m.area(), o)}, {"cached_ids", array(m.cached_ids(), "string", o)}};
}
json to_json(const autoware_map_msgs::srv::GetDifferentialPointCloudMap_Response& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)},
          {"new_pointcloud_with_ids", message_array(m.new_pointcloud_with_ids(), o)},
          {"ids_to_remove", array(m.ids_to_remove(), "string", o)}};
}
json to_json(const tf2_msgs::msg::TFMessage& m, const JsonOptions& o) {
  return {{"transforms", message_array(m.transforms(), o)}};
}
json to_json(const diagnostic_msgs::msg::KeyValue& m, const JsonOptions&) {
  return {{"key", m.key()}, {"value", m.value()}};
}
json to_json(const diagnostic_msgs::msg::DiagnosticStatus& m, const JsonOptions& o) {
  return {{"level", m.level()}, {"name", m.name()}, {"message", m.message()}, {"hardware_id", m.hardware_id()},
          {"values", message_array(m.values(), o)}};
}
json to_json(const diagnostic_msgs::msg::DiagnosticArray& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)}, {"status", message_array(m.status(), o)}};
}
json to_json(const nav_msgs::msg::Odometry& m, const JsonOptions& o) {
  return {{"header", to_json(m.header(), o)},
          {"child_frame_id", m.child_frame_id()},
          {"pose", to_json(m.pose(), o)},
          {"twist", to_json(m.twist(), o)}};
}
json to_json(const rmw_dds_common::msg::ParticipantEntitiesInfo& m, const JsonOptions& o) {
  auto gid = [&](const rmw_dds_common::msg::Gid& g) { return json{{"data", array(g.data(), "uint8", o)}}; };
  json nodes = json::array();
  for (const auto& n : m.node_entities_info_seq()) {
    json readers = json::array(), writers = json::array();
    for (const auto& g : n.reader_gid_seq()) readers.push_back(gid(g));
    for (const auto& g : n.writer_gid_seq()) writers.push_back(gid(g));
    nodes.push_back({{"node_namespace", n.node_namespace().to_string()},
                     {"node_name", n.node_name().to_string()},
                     {"reader_gid_seq", readers},
                     {"writer_gid_seq", writers}});
  }
  return {{"gid", gid(m.gid())}, {"node_entities_info_seq", nodes}};
}

namespace {

void yaml(std::ostringstream& out, const json& v, int indent) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (v.is_object()) {
    for (const auto& [k, x] : v.items()) {
      out << pad << k << ":";
      if ((x.is_object() && !x.empty()) || (x.is_array() && !x.empty() && (x[0].is_object() || x[0].is_array()))) {
        out << "\n";
        yaml(out, x, indent + 2);
      } else if (x.is_array()) {
        out << (x.empty() ? " []\n" : "\n");
        for (const auto& e : x) out << pad << "- " << e.dump() << "\n";
      } else {
        out << " " << (x.is_string() ? x.get<std::string>() : x.dump()) << "\n";
      }
    }
  } else if (v.is_array()) {
    for (const auto& e : v) {
      std::ostringstream inner;
      yaml(inner, e, indent + 2);
      std::string s = inner.str();
      s.replace(static_cast<std::size_t>(indent), 2, "- ");  // the first key goes on the dash line
      out << s;
    }
  }
}

}  // namespace

std::string to_yaml(const json& tree) {
  std::ostringstream out;
  yaml(out, tree, 0);
  out << "---\n";
  return out.str();
}

}  // namespace ndtloc::tools
