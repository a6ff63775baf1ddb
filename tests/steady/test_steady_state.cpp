// A matcher session in steady state, counted rather than timed: a scan costs no heap allocation once
// warm, and the heap in use does not grow with the number of scans (a daemon runs for months). Its own executable: it replaces the global operator new to count.
#include <gtest/gtest.h>

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <thread>
#include <vector>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/runtime/matcher_session.hpp"
#include "ndtloc/transport/participant.hpp"
#include "test_support.hpp"

namespace {

std::atomic<std::uint64_t> g_allocations{0};
thread_local std::uint64_t t_allocations = 0;  // this thread's: the matcher's, not the middleware's
std::atomic<std::int64_t> g_bytes_in_use{0};

void* counted(void* p) {
  if (!p) throw std::bad_alloc();
  ++g_allocations;
  ++t_allocations;
  g_bytes_in_use += static_cast<std::int64_t>(malloc_usable_size(p));
  return p;
}
void release(void* p) noexcept {
  if (!p) return;
  g_bytes_in_use -= static_cast<std::int64_t>(malloc_usable_size(p));
  std::free(p);
}
std::size_t aligned_size(std::size_t n, std::align_val_t a) {
  const auto al = static_cast<std::size_t>(a);
  return (std::max<std::size_t>(n, 1) + al - 1) / al * al;
}

}  // namespace

void* operator new(std::size_t n) { return counted(std::malloc(std::max<std::size_t>(n, 1))); }
void* operator new[](std::size_t n) { return counted(std::malloc(std::max<std::size_t>(n, 1))); }
void* operator new(std::size_t n, std::align_val_t a) {
  return counted(std::aligned_alloc(static_cast<std::size_t>(a), aligned_size(n, a)));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted(std::aligned_alloc(static_cast<std::size_t>(a), aligned_size(n, a)));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return operator new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return operator new[](n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }

namespace ndtloc {
namespace {

// The demo scan at its pose, again and again, 0.1 s apart: a vehicle at rest, tracking.
TEST(SteadyState, AWarmSessionAllocatesNothingAndTheHeapDoesNotGrow) {
  const std::vector<Eigen::Vector3f> map_points = finite_points(testing::make_town_block_cloud());
  const std::vector<Eigen::Vector3f> scan = finite_points(testing::make_town_block_scan());
  const auto p = testing::demo_scan_pose();
  testing::TempDir dir;
  runtime::SessionOptions o;
  o.localizer.filter.leaf = Eigen::Vector3d::Constant(1.0);
  o.threads = 2;
  o.localizer.min_nvtl = 1.0;  // this generated block scores 1.27 at 1 m voxels
  o.trajectory_out = dir.file("estimate.tum");  // streamed: costs nothing that grows
  runtime::MatcherSession session(o, nullptr, "steady");
  session.set_map(NdtMap::build(map_points, o.map));
  // Where the scan was taken, composed as the generator composes it.
  session.offer_initial_pose(Eigen::Translation3d(p[0], p[1], p[2]) * Eigen::AngleAxisd(p[3], Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(p[4], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(p[5], Eigen::Vector3d::UnitZ()));
  // Per-point times over the 0.1 s sweep: every scan is deskewed too.
  std::vector<float> dt(scan.size());
  for (std::size_t i = 0; i < dt.size(); ++i) dt[i] = -0.1f + 0.1f * static_cast<float>(i) / static_cast<float>(dt.size());
  double t = 1000;
  auto run = [&](int scans) {
    for (int i = 0; i < scans; ++i, t += 0.1) {
      const auto& r = session.process(static_cast<std::uint64_t>(i), t - 0.1, t, scan, dt, std::chrono::steady_clock::now());
      ASSERT_TRUE(r.good) << "scan " << i << ": " << r.reason << ", nvtl " << r.nvtl;
    }
  };
  run(20);  // warm: buffers reach their sizes
  const std::int64_t warm_bytes = g_bytes_in_use;
  const std::uint64_t a0 = g_allocations;
  run(50);
  const std::int64_t bytes_50 = g_bytes_in_use;
  const std::uint64_t allocations = g_allocations - a0;
  run(150);
  const std::int64_t bytes_200 = g_bytes_in_use;
  std::printf("heap in use: warm %lld B, +50 scans %lld B, +200 scans %lld B; %llu allocations in 50 scans\n",
              static_cast<long long>(warm_bytes), static_cast<long long>(bytes_50), static_cast<long long>(bytes_200),
              static_cast<unsigned long long>(allocations));
  EXPECT_EQ(session.statistics().processed, 220u);
  // Deskew, downsample, match, check and record into buffers that are already there.
  EXPECT_EQ(allocations, 0u);
  // Nothing kept per scan: the heap is what it was when warm, 50 scans or 200 later.
  EXPECT_EQ(bytes_50, warm_bytes);
  EXPECT_EQ(bytes_200, warm_bytes);
}

// A session on the generated town block, started where its scan was taken.
runtime::SessionOptions block_session_options() {
  const auto p = testing::demo_scan_pose();
  runtime::SessionOptions o;
  o.localizer.filter.leaf = Eigen::Vector3d::Constant(1.0);
  o.localizer.min_nvtl = 1.0;  // this generated block scores 1.27 at 1 m voxels
  o.initial_pose = Vector6d();
  *o.initial_pose << p[0], p[1], p[2], p[3], p[4], p[5];
  return o;
}

// With DDS: what publishing the pose, /tf and the status costs the matching thread per scan once
// warm (the middleware's own threads are not counted). Before the publisher kept its messages it
// was 24 a scan.
TEST(SteadyState, PublishingCostsTheMatcherThread) {
  const std::vector<Eigen::Vector3f> map_points = finite_points(testing::make_town_block_cloud());
  const std::vector<Eigen::Vector3f> scan = finite_points(testing::make_town_block_scan());
  const runtime::SessionOptions o = block_session_options();
  transport::ParticipantOptions po;
  po.node_name = "steady";
  po.domain_id = testing::test_domain_id();
  transport::Participant participant(po);
  runtime::MatcherSession session(o, &participant, "steady");
  session.build_map(map_points);
  double t = 1000;
  std::uint64_t seq = 0;
  auto run = [&](int scans) {
    for (int i = 0; i < scans; ++i, ++seq, t += 0.1) {
      const auto& r = session.process(seq, t - 0.1, t, scan, {}, std::chrono::steady_clock::now());
      ASSERT_TRUE(r.good) << r.reason;
    }
  };
  run(20);
  // Counted per scan: the middleware now and then allocates once more on the writing thread (a
  // heartbeat or acknack handled there, seen under ASan on a loaded machine), which is not a cost
  // per scan; the median per scan is.
  std::vector<std::uint64_t> per_scan;
  per_scan.reserve(50);
  std::uint64_t total = 0;
  for (int i = 0; i < 50; ++i) {
    const std::uint64_t a0 = t_allocations;
    run(1);
    per_scan.push_back(t_allocations - a0);
    total += per_scan.back();
  }
  std::nth_element(per_scan.begin(), per_scan.begin() + 25, per_scan.end());
  const std::uint64_t median = per_scan[25];
  std::printf("matcher thread: %llu allocations in 50 published scans, median %llu a scan\n",
              static_cast<unsigned long long>(total), static_cast<unsigned long long>(median));
  // Ours are none: the publisher refills its messages in place (the monitors' status message too).
  // What remains (20 a scan with Fast DDS 2.9, traced) is the middleware's reliable writers -
  // StatefulWriter::check_acked_status's std::function over the matched readers - five for each of
  // /localized_pose, /tf, /ndt_status and /diagnostics.
  EXPECT_LE(median, 4u * 5);
}

std::size_t threads_of_this_process() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& task : std::filesystem::directory_iterator("/proc/self/task")) ++n;
  return n;
}

// ndt.threads bounds everything the session runs in parallel (map build, deskew, downsampling, NDT):
// at one thread no worker thread is ever started. Anything run outside the session's arena would
// start TBB's default pool (a worker per further core) and show here. Each ctest case is its own
// process, so nothing before it started a pool.
TEST(SteadyState, OneThreadStartsNoWorkerThread) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "one core: no worker would start either way";
  const std::vector<Eigen::Vector3f> map_points = finite_points(testing::make_town_block_cloud());
  const std::vector<Eigen::Vector3f> scan = finite_points(testing::make_town_block_scan());
  runtime::SessionOptions o = block_session_options();
  o.threads = 1;
  o.localizer.background_search = false;  // its thread would be the one expected
  const std::size_t before = threads_of_this_process();
  runtime::MatcherSession session(o, nullptr, "threads");
  session.build_map(map_points);
  std::vector<float> dt(scan.size(), -0.05f);
  for (int i = 0; i < 10; ++i) {
    const double t = 1000 + 0.1 * i;
    const auto& r = session.process(static_cast<std::uint64_t>(i), t - 0.1, t, scan, dt, std::chrono::steady_clock::now());
    ASSERT_TRUE(r.good) << r.reason;
  }
  EXPECT_EQ(threads_of_this_process(), before);
}

}  // namespace
}  // namespace ndtloc
