// Real data the localizer was never tuned on, with its defaults, as a new user runs it: every sequence
// under ../shared/data/sequences (keyframes of a LiDAR SLAM run: scans/, poses_kitti.txt, times.txt)
// gets a map of its even keyframes (`ndtloc map build --every 2 --leaf 0.2`), and `ndtloc localize`
// with no configuration localizes every keyframe from the first reference pose. A keyframe counts
// when it is tracking within the bound of its reference pose; none tracking may be far off.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

std::string cli(const std::string& args) { return std::string(NDTLOC_CLI) + " " + args; }

struct Outcome {
  int keyframes = 0, within = 0, tracking = 0;
  double worst_tracked = 0;
};

// The reference's own error sets the bound: SLAM poses good to a few centimetres, Riverside02's to
// about 0.12 m (SOURCES.md).
double bound_for(const std::string& name) { return name == "mulran_riverside02" ? 0.3 : 0.1; }

Outcome localize_sequence(const std::filesystem::path& seq, const testing::TempDir& dir) {
  const std::string name = seq.filename().string(), poses = (seq / "poses_kitti.txt").string();
  const std::string map = dir.file(name + ".pcd"), out = dir.file(name + ".tum");
  const auto built = testing::run_command(cli("map build --json --scans " + (seq / "scans").string() + " --poses " + poses +
                                              " --format kitti --every 2 --leaf 0.2 --out " + map));
  EXPECT_EQ(built.status, 0) << built.out;
  const auto run = testing::run_command(cli("localize --json --map " + map + " --scans " + (seq / "scans").string() +
                                            " --initial-from " + poses + " --trajectory " + out));
  EXPECT_EQ(run.status, 0) << run.out;
  const Trajectory reference = io::read_kitti_poses(poses, io::read_times((seq / "times.txt").string()));
  const Trajectory estimate = io::read_tum(out);
  Outcome o;
  o.keyframes = static_cast<int>(reference.poses.size());
  for (const StampedPose& p : estimate.poses) {
    const auto truth = pose_at(reference, p.t, 0, kSameStamp);
    if (!truth || p.extra.empty() || p.extra.back() != 1) continue;  // the last column: 1 when tracking
    const double error = (truth->translation() - p.pose.translation()).norm();
    ++o.tracking;
    o.within += error <= bound_for(name);
    o.worst_tracked = std::max(o.worst_tracked, error);
  }
  std::printf("%s: %d of %d keyframes tracking within %.1f m (%d tracking), worst tracking pose %.3f m off\n",
              name.c_str(), o.within, o.keyframes, bound_for(name), o.tracking, o.worst_tracked);
  return o;
}

// What each shared sequence reaches with the defaults, with a margin for the global search's time
// budget on a slower machine (issue 35's goal is 99 % on all): KAIST03 21 of 21 here, the Livox
// Avia's narrow view 450 of 457; Riverside02 151 of 281: once a loss on its sparse road outlasts
// the prediction, the whole-map search does not find it again. Never a tracking pose more than
// 0.5 m off, on any sequence.
TEST(RealSequences, DefaultsTrackEveryKindOfSensorAndNeverReportAWrongPose) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const std::map<std::string, double> share = {{"mulran_kaist03", 0.95}, {"hku_mb_livox", 0.95}, {"mulran_riverside02", 0.48}};
  const testing::TempDir dir;
  int sequences = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data / "sequences")) {
    if (!std::filesystem::exists(entry.path() / "poses_kitti.txt")) continue;
    ++sequences;
    const Outcome o = localize_sequence(entry.path(), dir);
    const auto wanted = share.find(entry.path().filename().string());
    // A sequence added to the folder is held to the one promise every sequence keeps.
    if (wanted != share.end()) EXPECT_GE(o.within, wanted->second * o.keyframes) << entry.path();
    EXPECT_LE(o.worst_tracked, 0.5) << entry.path();
  }
  EXPECT_GT(sequences, 0);
}

}  // namespace
}  // namespace ndtloc
