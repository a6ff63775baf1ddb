// The daemon's own loop: what fails while a scan is handled after matching (publishing, fusion, the
// caller's on_scan) is that scan's failure, not the daemon's.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "ndtloc/core/pose.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

TEST(Daemon, AScanWhoseHandlingThrowsIsCountedAndTheNextOnesGoOn) {
  const testing::TempDir dir;
  io::write_pcd(dir.file("map.pcd"), testing::make_town_block_cloud(), io::PcdData::Binary);
  const std::filesystem::path scans = dir.path() / "scans";
  std::filesystem::create_directories(scans);
  const PointCloud scan = testing::make_town_block_scan();
  constexpr int kScans = 5;
  std::FILE* times = std::fopen((scans / "times.txt").c_str(), "w");
  ASSERT_NE(times, nullptr);
  for (int k = 0; k < kScans; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.pcd", k);
    io::write_pcd((scans / name).string(), scan, io::PcdData::Binary);
    std::fprintf(times, "%.1f\n", 0.1 * k);  // standing still: the same scan each time
  }
  std::fclose(times);

  runtime::RunConfig c;
  c.map_pcd = dir.file("map.pcd");
  c.source = "scans", c.scans = scans.string(), c.speed = 0;
  c.dds = false, c.print_scans = false;
  c.filter.leaf = Eigen::Vector3d::Constant(0.5);
  const auto p = testing::demo_scan_pose();
  c.initial_pose = (Vector6d() << p[0], p[1], p[2], p[3], p[4], p[5]).finished();
  runtime::Daemon daemon(c);

  int seen = 0;
  const std::atomic<bool> stop{false};
  const runtime::DaemonSummary s = daemon.run(stop, [&](const runtime::ScanRecord&) {
    if (++seen == 2) throw std::runtime_error("the caller's output failed");
  });
  EXPECT_EQ(seen, kScans);  // every scan after the failing one still reached the caller
  EXPECT_EQ(s.processed, static_cast<std::uint64_t>(kScans));
  EXPECT_EQ(s.failed_scans, 1u);
  EXPECT_EQ(s.good, static_cast<std::uint64_t>(kScans));
}

}  // namespace
}  // namespace ndtloc
