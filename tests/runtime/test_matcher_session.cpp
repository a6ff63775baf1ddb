// The matcher session's searches: the re-localization off the matching path (a lost scan is matched
// at the prediction only, the search runs on the session's low-priority worker, and the scan after it
// reports in is tracked at the pose it found), and the global search of a rough /initialpose.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/runtime/matcher_session.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

// The town block, and a scan of it within 30 m of `truth` (every 7th map point, in base_link).
struct Block {
  std::vector<Eigen::Vector3f> world = finite_points(testing::make_town_block_cloud());
  Eigen::Isometry3d truth = pose_from_vector((Vector6d() << 2, -6, 0.1, 0, 0, 0.3).finished());
  std::vector<Eigen::Vector3f> scan = scan_at(truth);
  std::vector<Eigen::Vector3f> scan_at(const Eigen::Isometry3d& pose) const {
    std::vector<Eigen::Vector3f> out;
    const Eigen::Isometry3f inv = pose.inverse().cast<float>();
    for (std::size_t i = 0; i < world.size(); i += 7)
      if (const Eigen::Vector3f p = inv * world[i]; p.head<2>().norm() < 30) out.push_back(p);
    return out;
  }
};

// Inline searches, the block's voxels at a 0.5 m leaf, starting at the truth.
runtime::SessionOptions inline_session_at(const Block& b) {
  runtime::SessionOptions o;
  o.localizer.filter.leaf = Eigen::Vector3d::Constant(0.5);
  o.localizer.min_nvtl = 1.0;
  o.localizer.background_search = false;
  o.initial_pose = vector_from_pose(b.truth);
  return o;
}

TEST(MatcherSession, SearchesOffTheMatchingPathAndTracksWhatItFinds) {
  const Block b;
  const std::vector<Eigen::Vector3f>& world = b.world;
  const Eigen::Isometry3d& truth = b.truth;
  const std::vector<Eigen::Vector3f>& scan = b.scan;

  runtime::SessionOptions o;
  o.map.resolution = 1.0;
  o.localizer.filter.leaf = Eigen::Vector3d::Constant(0.5);
  o.localizer.min_nvtl = 1.0;  // this block scores 1.32 when right
  o.map_resolutions = {1.0};   // one level: its basin does not reach the start (the pyramid's does)
  ASSERT_TRUE(o.localizer.background_search);  // a real-time session's default
  o.initial_pose = vector_from_pose(truth * pose_from_vector((Vector6d() << -2.0, 0.5, 0, 0, 0, -0.17).finished()));
  runtime::MatcherSession session(o, nullptr, "test");
  session.build_map(world);

  int searching = 0;
  bool good = false;
  // Scans keep coming until the search reports in; a generous bound only so a broken search cannot
  // hang the suite (under a loaded CI machine the low-priority worker gets little of the CPU).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  for (int k = 0; !good && std::chrono::steady_clock::now() < give_up; ++k) {
    const double t = 0.1 * (k + 1);
    const runtime::ScanRecord& r = session.process(k, t - 0.1, t, scan, {}, runtime::MatcherSession::Clock::now());
    EXPECT_EQ(r.starts, 1) << k;  // never more than the prediction on the matching path
    good = r.good;
    if (!good) {
      EXPECT_TRUE(r.searching) << k;
      ++searching;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the time to the next scan
    } else {
      EXPECT_LT((r.pose.translation() - truth.translation()).norm(), 0.05);
    }
  }
  EXPECT_TRUE(good);
  EXPECT_GT(searching, 0);
}

// A rough /initialpose (RViz's click: metres and tens of degrees off) with its covariance: the match
// there fails, the global search within three sigma finds the pose, and the next scan tracks. Without
// the covariance the same click is only a start for the local search.
TEST(MatcherSession, AnInitialPoseIsSearchedWithinItsCovariance) {
  const Block b;
  const std::vector<Eigen::Vector3f>& world = b.world;
  const Eigen::Isometry3d& truth = b.truth;
  const std::vector<Eigen::Vector3f>& scan = b.scan;
  runtime::SessionOptions o;
  o.localizer.filter.leaf = Eigen::Vector3d::Constant(0.5);
  o.localizer.min_nvtl = 1.0;
  o.localizer.background_search = false;  // inline: the test knows when it ran
  o.localizer.search_iterations = 1;      // the local search gets no further than its first start
  runtime::MatcherSession session(o, nullptr, "test");
  session.build_map(world);
  // 9 m and 50 degrees off; sigma 4 m and 25 degrees.
  const Eigen::Isometry3d click = truth * pose_from_vector((Vector6d() << -7, 5.5, 0, 0, 0, 50 * M_PI / 180).finished());
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  covariance(0, 0) = covariance(1, 1) = 16;
  covariance(5, 5) = std::pow(25 * M_PI / 180, 2);
  session.offer_initial_pose(click, covariance);
  int first_good = -1;
  for (int k = 0; k < 30 && first_good < 0; ++k) {
    const double t = 0.1 * (k + 1);
    const runtime::ScanRecord& r = session.process(k, t - 0.1, t, scan, {}, runtime::MatcherSession::Clock::now());
    if (!r.good) continue;
    first_good = k;
    EXPECT_LT((r.pose.translation() - truth.translation()).norm(), 0.05);
  }
  EXPECT_GE(first_good, 1);  // the first scan fails at the click, and the search places the second
  EXPECT_LE(first_good, 12);
}

// A looping recording: the car drives 2 m and stops; then the scans start again from the first
// stamp at the first place. A scan a little older than the last came late and is skipped; one far
// older means the clock went back: the session starts again from its initial pose (here the
// configured one) rather than predicting from where the car was in "the future", and tracks.
TEST(MatcherSession, TheClockGoingBackStartsTheSessionAgain) {
  const Block b;
  runtime::MatcherSession session(inline_session_at(b), nullptr, "test");
  session.build_map(b.world);
  const auto ahead = [&](double metres) { return b.truth * Eigen::Translation3d(metres, 0, 0); };
  const auto process = [&](std::uint64_t k, double t, const std::vector<Eigen::Vector3f>& scan) {
    return session.process(k, t - 0.1, t, scan, {}, runtime::MatcherSession::Clock::now());
  };
  std::uint64_t k = 0;
  for (int i = 0; i < 20; ++i) {  // 1 m/s for 2 s, then standing for 1 s
    const double x = std::min(0.1 * i, 2.0);
    const runtime::ScanRecord& r = process(k++, 1000.1 + 0.1 * i, b.scan_at(ahead(x)));
    EXPECT_TRUE(r.good) << i;
    EXPECT_LT((r.pose.translation() - ahead(x).translation()).norm(), 0.05) << i;
  }
  for (int i = 20; i < 30; ++i) EXPECT_TRUE(process(k++, 1000.1 + 0.1 * i, b.scan_at(ahead(2.0))).good) << i;
  // Late by half a second: skipped, the pose unchanged.
  EXPECT_EQ(process(k++, 1002.5, b.scan_at(ahead(2.0))).skipped, "older than the last scan");
  EXPECT_EQ(session.statistics().clock_jumps, 0u);
  // The recording again from its start.
  for (int i = 0; i < 5; ++i) {
    const runtime::ScanRecord& r = process(k++, 1000.1 + 0.1 * i, b.scan_at(ahead(0.1 * i)));
    EXPECT_TRUE(r.skipped.empty()) << i;
    EXPECT_TRUE(r.good) << i << ": " << r.reason;
    EXPECT_LT((r.pose.translation() - ahead(0.1 * i).translation()).norm(), 0.05) << i;
  }
  EXPECT_EQ(session.statistics().clock_jumps, 1u);
  EXPECT_EQ(session.statistics().skipped.at("older than the last scan"), 1u);
}

// A wrong /initialpose while tracking (an operator's click 15 m and 40 degrees off, with no
// covariance to search within): the next scan, matched from it, is not believed, and its status
// says so at once - WARN or ERROR from the scan after the pose was given.
TEST(MatcherSession, AWrongInitialPoseIsFlaggedAtTheNextScan) {
  const Block b;
  runtime::SessionOptions o = inline_session_at(b);
  o.deadline_ms = 1e4;  // the level is judged here, not the machine's speed (a sanitizer build's matches)
  runtime::MatcherSession session(o, nullptr, "test");
  session.build_map(b.world);
  int k = 0;
  const auto process = [&] {
    const double t = 1000.1 + 0.1 * k;
    return session.process(static_cast<std::uint64_t>(k++), t - 0.1, t, b.scan, {}, runtime::MatcherSession::Clock::now());
  };
  for (int i = 0; i < 10; ++i) {
    const runtime::ScanRecord& r = process();
    ASSERT_TRUE(r.good) << r.reason;
    EXPECT_EQ(r.verdict.level, DiagnosticLevel::Ok) << i;
  }
  session.offer_initial_pose(b.truth * pose_from_vector((Vector6d() << 15, -4, 0, 0, 0, 40 * M_PI / 180).finished()));
  const runtime::ScanRecord& r = process();
  EXPECT_FALSE(r.good);
  EXPECT_GE(r.verdict.level, DiagnosticLevel::Warn);
  EXPECT_NE(r.verdict.state, DiagnosticLevel::Ok);
}

}  // namespace
}  // namespace ndtloc
