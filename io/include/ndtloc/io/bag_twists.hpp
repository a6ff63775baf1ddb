// Measured body rates out of a recording, for replays beside its scans: wheel odometry
// (nav_msgs/Odometry, the twist in its child frame) or a gyro (sensor_msgs/Imu, the angular velocity
// in the message's frame), stamped by their headers as a message carries them.
#pragma once

#include <string>

#include <vector>

#include "ndtloc/core/odometry.hpp"
#include "ndtloc/io/ros_messages.hpp"

namespace ndtloc::io {

// Every sample of the topic, in a buffer that keeps them all (as read_odometry_csv). Throws BagError
// when the recording has no such topic or it is of another type; a message that does not decode is
// skipped.
TwistBuffer read_odometry_bag(const std::string& path, const std::string& topic);
TwistBuffer read_imu_bag(const std::string& path, const std::string& topic);
// A NavSatFix topic's messages, in recorded order (for the GNSS start).
std::vector<msg::NavSatFix> read_fixes_bag(const std::string& path, const std::string& topic);

}  // namespace ndtloc::io
