// Scans out of recordings for the daemon's receive thread: a folder of scans with their times
// (source.type: scans), or a bag's cloud, packet or planar scan topic (source.type: bag:
// sensor_msgs/PointCloud2, velodyne_msgs/VelodyneScan, Ouster PacketMsg, sensor_msgs/LaserScan),
// paced by their stamps or as fast as possible.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "ndtloc/runtime/sensor_scan.hpp"

namespace ndtloc::runtime {

struct RecordedSourceOptions {
  std::string scans, times;  // a scan folder and its times file ("": the folder's times.txt)
  std::string bag, topic;    // a recording and its cloud or packet topic
  double speed = 0;          // factor of real time; 0 = as fast as possible
};

// Calls offer() for every scan until the recording ends or stop() is true. Packets go through
// `decoder`. A message that does not decode is counted in `skipped` by reason and passed over.
// Throws std::runtime_error when the recording cannot be opened or has no such topic.
void read_recorded_scans(const RecordedSourceOptions& options, const std::function<bool()>& stop, ScanDecoder& decoder,
                         const std::function<void(SensorScan&&)>& offer, std::map<std::string, std::uint64_t>& skipped);

}  // namespace ndtloc::runtime
