// ROS 2 message definitions (ros2msg, as rosbag2 stores them in MCAP schemas) of the types ndtloc
// records: each type's fields, then every type it uses after a line of '=' and "MSG: pkg/Type".
#include <set>
#include <string>
#include <vector>

#include "ndtloc/io/ros_messages.hpp"

namespace ndtloc::io::msg {
namespace {

struct Definition {
  const char* name;  // "pkg/Type", as the MSG: lines name it
  const char* text;
  std::vector<const char*> uses;
};

const std::vector<Definition>& definitions() {
  static const std::vector<Definition> d = {
      {"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n", {}},
      {"std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n", {"builtin_interfaces/Time"}},
      {"geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n", {}},
      {"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n", {}},
      {"geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", {}},
      {"geometry_msgs/Pose", "Point position\nQuaternion orientation\n", {"geometry_msgs/Point", "geometry_msgs/Quaternion"}},
      {"geometry_msgs/PoseWithCovariance", "Pose pose\nfloat64[36] covariance\n", {"geometry_msgs/Pose"}},
      {"geometry_msgs/Twist", "Vector3 linear\nVector3 angular\n", {"geometry_msgs/Vector3"}},
      {"geometry_msgs/TwistWithCovariance", "Twist twist\nfloat64[36] covariance\n", {"geometry_msgs/Twist"}},
      {"geometry_msgs/Transform", "Vector3 translation\nQuaternion rotation\n", {"geometry_msgs/Vector3", "geometry_msgs/Quaternion"}},
      {"geometry_msgs/TransformStamped", "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
       {"std_msgs/Header", "geometry_msgs/Transform"}},
      {"geometry_msgs/PoseWithCovarianceStamped", "std_msgs/Header header\nPoseWithCovariance pose\n",
       {"std_msgs/Header", "geometry_msgs/PoseWithCovariance"}},
      {"geometry_msgs/TwistWithCovarianceStamped", "std_msgs/Header header\nTwistWithCovariance twist\n",
       {"std_msgs/Header", "geometry_msgs/TwistWithCovariance"}},
      {"sensor_msgs/PointField",
       "uint8 INT8 = 1\nuint8 UINT8 = 2\nuint8 INT16 = 3\nuint8 UINT16 = 4\nuint8 INT32 = 5\nuint8 UINT32 = 6\n"
       "uint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n",
       {}},
      {"sensor_msgs/PointCloud2",
       "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\nuint32 point_step\n"
       "uint32 row_step\nuint8[] data\nbool is_dense\n",
       {"std_msgs/Header", "sensor_msgs/PointField"}},
      {"sensor_msgs/Imu",
       "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n"
       "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n"
       "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
       {"std_msgs/Header", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"}},
      {"sensor_msgs/NavSatStatus",
       "int8 STATUS_NO_FIX = -1\nint8 STATUS_FIX = 0\nint8 STATUS_SBAS_FIX = 1\nint8 STATUS_GBAS_FIX = 2\nint8 status\n"
       "uint16 SERVICE_GPS = 1\nuint16 SERVICE_GLONASS = 2\nuint16 SERVICE_COMPASS = 4\nuint16 SERVICE_GALILEO = 8\n"
       "uint16 service\n",
       {}},
      {"sensor_msgs/NavSatFix",
       "std_msgs/Header header\nNavSatStatus status\nfloat64 latitude\nfloat64 longitude\nfloat64 altitude\n"
       "float64[9] position_covariance\nuint8 COVARIANCE_TYPE_UNKNOWN = 0\nuint8 COVARIANCE_TYPE_APPROXIMATED = 1\n"
       "uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2\nuint8 COVARIANCE_TYPE_KNOWN = 3\nuint8 position_covariance_type\n",
       {"std_msgs/Header", "sensor_msgs/NavSatStatus"}},
      {"nav_msgs/Odometry",
       "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
       "geometry_msgs/TwistWithCovariance twist\n",
       {"std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/TwistWithCovariance"}},
      {"tf2_msgs/TFMessage", "geometry_msgs/TransformStamped[] transforms\n", {"geometry_msgs/TransformStamped"}},
      {"velodyne_msgs/VelodynePacket", "builtin_interfaces/Time stamp\nuint8[1206] data\n", {"builtin_interfaces/Time"}},
      {"velodyne_msgs/VelodyneScan", "std_msgs/Header header\nVelodynePacket[] packets\n",
       {"std_msgs/Header", "velodyne_msgs/VelodynePacket"}},
      {"ouster_sensor_msgs/PacketMsg", "uint8[] buf\n", {}},
      {"sensor_msgs/LaserScan",
       "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\nfloat32 time_increment\n"
       "float32 scan_time\nfloat32 range_min\nfloat32 range_max\nfloat32[] ranges\nfloat32[] intensities\n",
       {"std_msgs/Header"}},
      {"std_msgs/String", "string data\n", {}},
      {"rosgraph_msgs/Clock", "builtin_interfaces/Time clock\n", {"builtin_interfaces/Time"}},
      {"diagnostic_msgs/KeyValue", "string key\nstring value\n", {}},
      {"diagnostic_msgs/DiagnosticStatus",
       "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\nstring message\nstring hardware_id\n"
       "KeyValue[] values\n",
       {"diagnostic_msgs/KeyValue"}},
      {"diagnostic_msgs/DiagnosticArray", "std_msgs/Header header\nDiagnosticStatus[] status\n",
       {"std_msgs/Header", "diagnostic_msgs/DiagnosticStatus"}},
  };
  return d;
}

const Definition* find(const std::string& name) {
  for (const auto& d : definitions())
    if (name == d.name) return &d;
  return nullptr;
}

// The types a definition uses, depth first, each once.
void collect(const Definition& d, std::set<std::string>& seen, std::vector<const Definition*>& out) {
  for (const char* u : d.uses)
    if (seen.insert(u).second) {
      const Definition* used = find(u);
      out.push_back(used);
      collect(*used, seen, out);
    }
}

}  // namespace

std::string ros2msg_definition(Type type) { return ros2msg_definition(ros2_name(type)); }

std::string ros2msg_definition(std::string_view ros2_type) {
  std::string name(ros2_type);
  const auto msg = name.find("/msg/");
  if (msg == std::string::npos) return {};
  name.erase(msg, 4);
  const Definition* d = find(name);
  if (!d) return {};
  std::string text = d->text;
  std::set<std::string> seen;
  std::vector<const Definition*> used;
  collect(*d, seen, used);
  for (const Definition* u : used) text += std::string(80, '=') + "\nMSG: " + u->name + "\n" + u->text;
  return text;
}

}  // namespace ndtloc::io::msg
