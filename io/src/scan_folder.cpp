#include "ndtloc/io/scan_folder.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "ndtloc/io/mapped_file.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/trajectory.hpp"

namespace ndtloc::io {

namespace fs = std::filesystem;

ScanFolder read_scan_folder(const std::string& directory, const std::string& times_path) {
  ScanFolder f;
  f.directory = directory;
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) throw std::runtime_error(directory + ": not a directory");
  std::size_t pcd = 0, bin = 0;
  for (const auto& e : fs::directory_iterator(directory)) {
    const auto ext = e.path().extension();
    if (!e.is_regular_file() || (ext != ".pcd" && ext != ".bin")) continue;
    (ext == ".pcd" ? pcd : bin)++;
    f.files.push_back(e.path().string());
  }
  if (f.files.empty()) throw std::runtime_error(directory + ": no scans (.pcd or KITTI .bin files)");
  if (pcd && bin) throw std::runtime_error(directory + ": both .pcd and .bin scans; keep one kind in a folder");
  std::sort(f.files.begin(), f.files.end());
  std::string times = times_path;
  if (times.empty()) {
    for (const fs::path& candidate : {fs::path(directory) / "times.txt", fs::path(directory).parent_path() / "times.txt"})
      if (fs::exists(candidate)) {
        times = candidate.string();
        break;
      }
    if (times.empty()) throw std::runtime_error(directory + ": no times.txt in the folder or beside it (give the times file)");
  }
  f.times = read_times(times);
  if (f.times.size() != f.files.size())
    throw std::runtime_error(directory + ": " + std::to_string(f.files.size()) + " scans but " + std::to_string(f.times.size()) +
                             " times in " + times);
  return f;
}

PointCloud read_kitti_bin(const std::string& path) {
  const MappedFile file(path);
  const auto bytes = file.bytes();
  if (bytes.size() % 16 != 0)
    throw std::runtime_error(path + ": " + std::to_string(bytes.size()) + " bytes, not a whole number of 16-byte x y z intensity records");
  const std::size_t n = bytes.size() / 16;
  PointCloud cloud({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1},
                    {"intensity", ScalarType::Float32, 1}},
                   n, 1);
  for (std::size_t k = 0; k < 4; ++k) {
    float* out = reinterpret_cast<float*>(cloud.column_bytes(k).data());
    for (std::size_t i = 0; i < n; ++i) std::memcpy(out + i, bytes.data() + 16 * i + 4 * k, 4);
  }
  return cloud;
}

PointCloud read_scan(const std::string& path) {
  return fs::path(path).extension() == ".bin" ? read_kitti_bin(path) : read_pcd(path);
}

}  // namespace ndtloc::io
