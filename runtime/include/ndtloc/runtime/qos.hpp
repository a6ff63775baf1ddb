// The QoS of the scan topics (/lidar_points, /downsampled_pointcloud), one choice for every process:
// the sensor-data profile (best effort, as ROS drivers publish), or reliable with a deep history for
// a replay that must lose nothing.
#pragma once

#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

inline transport::Qos scan_qos(bool reliable) {
  return reliable ? transport::Qos::lossless() : transport::Qos::sensor_data();
}

}  // namespace ndtloc::runtime
