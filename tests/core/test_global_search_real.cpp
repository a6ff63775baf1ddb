// Global search and multi-resolution tracking on real data: the MulRan KAIST03 keyframes (Ouster
// OS1-64 on a car in a campus) with their SLAM poses, from ../shared/data (skipped without it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/score_grid.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/scan_folder.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

struct Keyframes {
  std::vector<std::vector<Eigen::Vector3f>> scans;  // body frame, as recorded
  Trajectory poses;                                 // world <- body
};

Keyframes read_keyframes(const std::filesystem::path& dir) {
  Keyframes k;
  const io::ScanFolder folder = io::read_scan_folder((dir / "scans").string());
  k.poses = io::read_kitti_poses((dir / "poses_kitti.txt").string(), folder.times);
  for (const std::string& f : folder.files) k.scans.push_back(finite_points(io::read_pcd(f)));
  return k;
}

// The map of the keyframes but `left_out` (-1: all), as `ndtloc map build --leaf 0.2` makes it.
std::vector<Eigen::Vector3f> map_without(const Keyframes& k, int left_out) {
  std::vector<Eigen::Vector3f> all;
  for (std::size_t i = 0; i < k.scans.size(); ++i) {
    if (static_cast<int>(i) == left_out) continue;
    const Eigen::Isometry3f t = k.poses.poses[i].pose.cast<float>();
    for (const Eigen::Vector3f& p : k.scans[i]) all.push_back(t * p);
  }
  VoxelGridOptions f;
  f.leaf = Eigen::Vector3d::Constant(0.2);
  return voxel_grid(all, f);
}

std::vector<Eigen::Vector3f> downsampled(const std::vector<Eigen::Vector3f>& scan) {
  VoxelGridOptions f;
  f.leaf = Eigen::Vector3d::Constant(1.0);
  return voxel_grid(scan, f);
}

// The defaults, as for any sensor; keyframes are saved deskewed.
LocalizerOptions keyframe_options() {
  LocalizerOptions o;
  o.filter.leaf = Eigen::Vector3d::Constant(1.0);
  o.deskew = false;
  return o;
}

double metres(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return (a.translation() - b.translation()).norm(); }
double degrees(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
}

// Leave one out: each keyframe searched for, with no prior, in the map of the other twenty.
TEST(GlobalSearchReal, EveryKaistKeyframeFoundInTheMapOfTheOthers) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const Keyframes k = read_keyframes(data / "sequences/mulran_kaist03");
  ASSERT_EQ(k.scans.size(), 21u);
  const std::vector<double> levels{4, 2, 1};
  const NdtRegistration ndt;
  GlobalSearchOptions options;  // the defaults: a search's match judged as the Localizer judges it
  int found = 0, wrong = 0, refused = 0;
  std::vector<double> times;
  for (int i = 0; i < 21; ++i) {
    const NdtPyramid maps = NdtPyramid::build(map_without(k, i), levels);
    const ScoreGrid grid = ScoreGrid::build(maps.finest());
    const GlobalSearchResult r = global_search(grid, maps, ndt, downsampled(k.scans[i]), {}, options);
    times.push_back(r.time_ms);
    const Eigen::Isometry3d& truth = k.poses.poses[static_cast<std::size_t>(i)].pose;
    const bool right = !r.hypotheses.empty() && metres(r.hypotheses[0].pose, truth) <= 0.5 &&
                       degrees(r.hypotheses[0].pose, truth) <= 2.0;
    if (r.accepted) (right ? found : wrong)++;
    else ++refused;
    if (!r.accepted || !right)
      std::printf("keyframe %d: %s, best %.2f m off: %s\n", i, r.accepted ? "WRONG" : "refused",
                  r.hypotheses.empty() ? -1.0 : metres(r.hypotheses[0].pose, truth), r.reason.c_str());
  }
  std::sort(times.begin(), times.end());
  std::printf("KAIST03 leave one out: %d found, %d wrong, %d refused of 21; time median %.0f ms, max %.0f ms\n", found,
              wrong, refused, times[10], times.back());
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(found, 18);
}

// Tracking the keyframes from a start 3 m and 10 degrees off the first pose: the pyramid's basin
// takes it in at once; the finest level alone needs its search.
TEST(GlobalSearchReal, PyramidTracksKaistFromAStartThreeMetresOff) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const Keyframes k = read_keyframes(data / "sequences/mulran_kaist03");
  const std::vector<Eigen::Vector3f> map = map_without(k, -1);
  for (const bool pyramid : {true, false}) {
    SCOPED_TRACE(pyramid ? "4, 2, 1 m" : "1 m");
    Localizer l(keyframe_options());
    l.set_maps(pyramid ? NdtPyramid::build(map, std::vector<double>{4, 2, 1}) : NdtPyramid::build(map, std::vector<double>{1}));
    Eigen::Isometry3d start = k.poses.poses[0].pose;
    start.translate(Eigen::Vector3d(2.4, 1.8, 0));  // 3 m
    start.rotate(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitZ()));
    l.set_initial_pose(k.poses.poses[0].t, start);
    int tracked = 0, first = -1, starts = 0;
    double worst = 0;
    for (std::size_t i = 0; i < k.scans.size(); ++i) {
      const Localization r = l.process(k.poses.poses[i].t, k.scans[i]);
      starts += r.starts;
      if (!r.good) continue;
      ++tracked;
      if (first < 0) first = static_cast<int>(i);
      worst = std::max(worst, metres(r.pose, k.poses.poses[i].pose));
    }
    std::printf("KAIST03 from 3 m / 10 deg off, %s: %d of 21 tracked, the first at keyframe %d, %d alignments, worst "
                "tracked error %.3f m\n", pyramid ? "4,2,1 m" : "1 m", tracked, first, starts, worst);
    EXPECT_LE(worst, 0.15);
    if (pyramid) {
      EXPECT_EQ(first, 0);
      EXPECT_EQ(tracked, 21);
    }
  }
}

// One alignment of each odd keyframe (1 m voxel grid) in the map of the even ones, started off its
// pose: the finest level alone against coarse to fine, at growing start errors.
TEST(GlobalSearchReal, PyramidWidensTheBasinOfOneAlignment) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const Keyframes k = read_keyframes(data / "sequences/mulran_kaist03");
  Keyframes even;
  for (std::size_t i = 0; i < k.scans.size(); i += 2) even.scans.push_back(k.scans[i]), even.poses.poses.push_back(k.poses.poses[i]);
  const std::vector<Eigen::Vector3f> map = map_without(even, -1);
  const NdtPyramid fine = NdtPyramid::build(map, std::vector<double>{1});
  const NdtPyramid pyramid = NdtPyramid::build(map, std::vector<double>{4, 2, 1});
  const NdtRegistration ndt;
  struct Offset {
    double metres, degrees;
  };
  for (const Offset off : {Offset{1.1, 3}, Offset{3, 10}, Offset{5, 15}}) {
    int fine_ok = 0, pyramid_ok = 0, tried = 0;
    double fine_ms = 0, pyramid_ms = 0;
    for (std::size_t i = 1; i < k.scans.size(); i += 2) {
      const std::vector<Eigen::Vector3f> scan = downsampled(k.scans[i]);
      const Eigen::Isometry3d& truth = k.poses.poses[i].pose;
      // A start off by `off` in a direction that turns with the keyframe (no lucky axis).
      const double a = 2.0 * static_cast<double>(i);
      Eigen::Isometry3d start = truth;
      start.translate(off.metres * Eigen::Vector3d(std::cos(a), std::sin(a), 0));
      start.rotate(Eigen::AngleAxisd((i % 4 == 1 ? 1 : -1) * off.degrees * M_PI / 180, Eigen::Vector3d::UnitZ()));
      const NdtResult f = align_coarse_to_fine(ndt, fine, scan, start);
      const NdtResult p = align_coarse_to_fine(ndt, pyramid, scan, start);
      fine_ok += metres(f.pose, truth) <= 0.1;
      pyramid_ok += metres(p.pose, truth) <= 0.1;
      fine_ms += f.time_ms, pyramid_ms += p.time_ms;
      ++tried;
    }
    std::printf("KAIST03 odd keyframes in the even ones' map, %.1f m / %.0f deg off: 1 m %d of %d within 0.1 m (%.1f ms "
                "each), 4,2,1 m %d of %d (%.1f ms each)\n", off.metres, off.degrees, fine_ok, tried, fine_ms / tried,
                pyramid_ok, tried, pyramid_ms / tried);
    EXPECT_GE(pyramid_ok, fine_ok);
    if (off.metres <= 3) { EXPECT_EQ(pyramid_ok, tried); }
  }
}

}  // namespace
}  // namespace ndtloc
