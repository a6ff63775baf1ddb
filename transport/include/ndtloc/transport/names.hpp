// ROS 2 names on DDS: topic /x is the DDS topic rt/x; type pkg/msg/Name is pkg::msg::dds_::Name_.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ndtloc::transport {

// "/lidar_points" or "lidar_points" -> "rt/lidar_points". Throws std::invalid_argument for a name ROS
// would reject (empty, a trailing or doubled '/', characters other than [A-Za-z0-9_/], a token
// starting with a digit).
std::string dds_topic_name(std::string_view ros_topic);
// A ROS 2 service on DDS as rmw_fastrtps names it: /map/get_x -> requests on rq/map/get_xRequest,
// replies on rr/map/get_xReply. Throws as dds_topic_name.
struct ServiceTopics {
  std::string request, reply;
};
ServiceTopics dds_service_topics(std::string_view ros_service);
// "rt/lidar_points" -> "/lidar_points"; nullopt for DDS topics that are not ROS topics.
std::optional<std::string> ros_topic_name(std::string_view dds_topic);

// "sensor_msgs/msg/PointCloud2" <-> "sensor_msgs::msg::dds_::PointCloud2_"; nullopt when malformed.
std::optional<std::string> dds_type_name(std::string_view ros_type);
std::optional<std::string> ros_type_name(std::string_view dds_type);

// The RIHS01 type hash (REP-2011) of a message ndtloc speaks, as ROS 2 from Iron on computes it
// ("sensor_msgs/msg/PointCloud2" -> "RIHS01_9198cabf..."), made from idl/ at configure time; empty
// for a type it does not know.
std::string_view ros_type_hash(std::string_view ros_type);

}  // namespace ndtloc::transport
