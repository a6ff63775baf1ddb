// The ROS 2 message types ndtloc speaks, as fastddsgen generates them from idl/ (plain data classes:
// std_msgs::msg::Header, sensor_msgs::msg::PointCloud2, ...). The X-macro lists each with its ROS
// type name, so code that must handle "any of them" (topic echo, explicit instantiations) is
// written once; a new message is added to NDTLOC_MESSAGES alone.
#pragma once

// The generated headers and NDTLOC_TOPIC_MESSAGES(X): X(C++ type, "pkg/msg/Name") for every
// message a topic may carry, made at configure time from the one list in transport/CMakeLists.txt.
#include "ndtloc_message_list.hpp"
