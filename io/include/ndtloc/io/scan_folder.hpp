// A folder of scans as datasets and SLAM systems leave them: 000000.pcd ... or KITTI's 000000.bin
// (float32 x, y, z, intensity records), in name order, each stamped by a times file (one time a line).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "ndtloc/core/point_cloud.hpp"

namespace ndtloc::io {

struct ScanFolder {
  std::string directory;
  std::vector<std::string> files;  // paths, in name order
  std::vector<double> times;       // seconds, one per file
};

// The scans of `directory` (all .pcd or all .bin) with `times_path`'s times, or - when it is empty - the
// times.txt in the folder or beside it (KITTI's sequences/NN/times.txt next to velodyne/). Throws
// std::runtime_error naming the folder when it holds no scans, mixes formats, or the counts differ.
ScanFolder read_scan_folder(const std::string& directory, const std::string& times_path = "");

// A KITTI velodyne .bin: x, y, z, intensity (float32). Throws std::runtime_error naming the file
// when its size is not a whole number of 16-byte records.
PointCloud read_kitti_bin(const std::string& path);
// A .pcd or a .bin, by its extension.
PointCloud read_scan(const std::string& path);

}  // namespace ndtloc::io
