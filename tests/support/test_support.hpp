// Helpers shared by the tests and benchmarks: where the real data lives, and generated clouds.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/trajectory.hpp"

namespace ndtloc::testing {

// The message of the std::runtime_error `read()` refuses its input with, or "" when it reads.
template <class Read>
std::string refusal(Read&& read) {
  try {
    read();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// ../shared/data beside the source tree (or $NDTLOC_SHARED_DATA), when it is there.
std::optional<std::filesystem::path> shared_data();

// A fresh, empty directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// x, y, z, intensity (float32), like a LiDAR map: points spread over a 200 m square, deterministic in seed.
PointCloud make_xyzi_cloud(std::size_t points, std::uint32_t seed = 1);

// One field of every scalar type, a count-3 field and a padding field; a few NaN/Inf points when
// with_non_finite. height > 1 makes it organized.
PointCloud make_all_types_cloud(std::size_t width, std::size_t height, std::uint32_t seed, bool with_non_finite);

// The bundled demo map (maps/demo/block.pcd): a 120 m x 120 m town block (sloped ground, box buildings,
// poles) sampled with jitter. Plain arithmetic on a fixed generator, so the output is bit-identical on
// every IEEE machine; a test holds the bundled file to it.
PointCloud make_town_block_cloud();

// The bundled demo scan (maps/demo/scan.pcd): the town block within 35 m of the vehicle at
// demo_scan_pose(), in the sensor frame, with 1 cm of range noise, on a 0.2 m voxel grid.
PointCloud make_town_block_scan();
// (x, y, z, roll, pitch, yaw) in metres and radians: where the demo scan was taken.
std::array<double, 6> demo_scan_pose();

// Whether pose p of a localizer's trajectory t was tracking (false without a state column).
inline bool tracking_in(const Trajectory& t, const StampedPose& p) { return tracking_state(t, p).value_or(false); }

// Runs a shell command; its stdout and stderr together, and its exit status (-1 if it did not exit).
struct CommandResult {
  int status = -1;
  std::string out;
};
CommandResult run_command(const std::string& command);

// A DDS domain id held by this process alone among the tests running now (a lock file per domain),
// so that tests run in parallel do not hear each other.
int test_domain_id();

}  // namespace ndtloc::testing

#define NDTLOC_SHARED_DATA_OR_SKIP(var)                                                \
  const auto var##_maybe = ::ndtloc::testing::shared_data();                          \
  if (!var##_maybe) GTEST_SKIP() << "../shared/data is absent: real-data test skipped"; \
  const std::filesystem::path& var = *var##_maybe
