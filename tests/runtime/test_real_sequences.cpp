// Real data the localizer was never tuned on, with its defaults, as a new user runs it: every sequence
// under ../shared/data/sequences (keyframes of a LiDAR SLAM run: scans/, poses_kitti.txt, times.txt)
// gets a map of its even keyframes (`ndtloc map build --every 2 --leaf 0.2`), and `ndtloc localize`
// with no configuration localizes every keyframe from the first reference pose. A keyframe counts
// when it is tracking within the bound of its reference pose; none tracking may be far off. A SLAM
// run's poses are not ground truth: keyframes whose reference disagrees with its neighbours' (below)
// are not counted, and the test says how many.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/scan_folder.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

std::string cli(const std::string& args) { return std::string(NDTLOC_CLI) + " " + args; }

struct Outcome {
  int keyframes = 0, judged = 0, within = 0, tracking = 0;
  double worst_tracked = 0;
  Consistency nees;  // of the tracking poses' covariance, the reference's own error added
  std::string said;  // what localize printed
};

// A SLAM run's poses are good to about 2 cm (issue 37); a simulator's are exact.
double reference_sigma_for(bool slam) { return slam ? 0.02 : 0.0; }

// The reference's own error sets the bound: SLAM poses good to a few centimetres, Riverside02's to
// about 0.12 m (SOURCES.md).
double bound_for(const std::string& name) { return name == "mulran_riverside02" ? 0.3 : 0.1; }

// The map of the even keyframes, as a user makes one from a SLAM run.
std::string build_map(const std::filesystem::path& seq, const testing::TempDir& dir) {
  const std::string map = dir.file(seq.filename().string() + ".pcd");
  const auto built = testing::run_command(cli("map build --json --scans " + (seq / "scans").string() + " --poses " +
                                              (seq / "poses_kitti.txt").string() + " --format kitti --every 2 --leaf 0.2 --out " + map));
  EXPECT_EQ(built.status, 0) << built.out;
  return map;
}

// Which keyframes' reference poses can judge a localizer: where the SLAM run's pose of a keyframe
// left out of the map agrees with the map its neighbours' poses built. Each odd keyframe is aligned
// from its reference pose against the map of the even ones (1 m voxels, the scan at a 0.5 m leaf): it
// agrees when the match stays within `bound` of it and fits at least 0.6 of what the sequence's odd
// keyframes typically fit there (their median NVTL; the localizer's own min_relative_fit). An even
// keyframe is in the map, so it agrees with itself: it is judged where its odd neighbours agree.
// (On Riverside02 the reference's speed climbs to 42-52 m/s from keyframe 220 on while consecutive
// scans there match each other unmoved; odd keyframes from 167 on fit 0.1-0.6 at their references.)
std::vector<bool> agreeing_references(const std::filesystem::path& seq, const std::string& map_path,
                                      const Trajectory& reference, double bound) {
  const std::size_t n = reference.poses.size();
  const NdtMap map = NdtMap::build(finite_points(io::read_map_cloud(map_path)), NdtMapOptions{});
  const NdtRegistration ndt;
  VoxelGridOptions leaf;
  leaf.leaf = Eigen::Vector3d::Constant(0.5);
  std::vector<double> moved(n, 0.0), nvtl(n, 0.0), odd;
  const io::ScanFolder scans = io::read_scan_folder((seq / "scans").string(), (seq / "times.txt").string());
  for (std::size_t k = 1; k < n && k < scans.files.size(); k += 2) {
    const std::vector<Eigen::Vector3f> scan = voxel_grid(finite_points(io::read_scan(scans.files[k])), leaf);
    const Eigen::Isometry3d& at = reference.poses[k].pose;
    const NdtResult r = ndt.align(map, scan, at);
    moved[k] = (r.pose.translation() - at.translation()).head<2>().norm();
    nvtl[k] = r.nvtl;
    odd.push_back(r.nvtl);
  }
  std::vector<bool> agrees(n, true);
  if (odd.empty()) return agrees;
  std::nth_element(odd.begin(), odd.begin() + static_cast<std::ptrdiff_t>(odd.size() / 2), odd.end());
  const double typical = odd[odd.size() / 2];
  for (std::size_t k = 1; k < n; k += 2) agrees[k] = moved[k] <= bound && nvtl[k] >= 0.6 * typical;
  for (std::size_t k = 0; k < n; k += 2) agrees[k] = (k == 0 || agrees[k - 1]) && (k + 1 >= n || agrees[k + 1]);
  return agrees;
}

// `judge_references`: count only keyframes whose reference agrees with its neighbours' (a SLAM run's);
// a simulator's reference is exact.
Outcome localize_sequence(const std::filesystem::path& seq, const testing::TempDir& dir, bool judge_references) {
  const std::string name = seq.filename().string(), poses = (seq / "poses_kitti.txt").string();
  const std::string map = build_map(seq, dir), out = dir.file(name + ".tum");
  const auto run = testing::run_command(cli("localize --json --map " + map + " --scans " + (seq / "scans").string() +
                                            " --initial-from " + poses + " --trajectory " + out));
  EXPECT_EQ(run.status, 0) << run.out;
  const Trajectory reference = io::read_kitti_poses(poses, io::read_times((seq / "times.txt").string()));
  const Trajectory estimate = io::read_tum(out);
  const std::vector<bool> judged = judge_references ? agreeing_references(seq, map, reference, bound_for(name))
                                                    : std::vector<bool>(reference.poses.size(), true);
  Outcome o;
  o.said = run.out;
  o.keyframes = static_cast<int>(reference.poses.size());
  o.judged = static_cast<int>(std::count(judged.begin(), judged.end(), true));
  for (const StampedPose& p : estimate.poses) {
    const auto truth = pose_at(reference, p.t, 0, kSameStamp);
    if (!truth || !testing::tracking_in(estimate, p)) continue;
    const double error = (truth->translation() - p.pose.translation()).norm();
    ++o.tracking;
    // Keyframes at the same stamps in both: the estimate's pose is the reference's keyframe k.
    const auto at = std::lower_bound(reference.poses.begin(), reference.poses.end(), p.t,
                                     [](const StampedPose& a, double t) { return a.t < t; });
    const auto k = static_cast<std::size_t>(at - reference.poses.begin());
    o.within += k < judged.size() && judged[k] && error <= bound_for(name);
    // Every tracking pose, judged or not, must be near its reference.
    o.worst_tracked = std::max(o.worst_tracked, error);
  }
  EvalOptions consistency;
  consistency.reference_sigma = reference_sigma_for(judge_references);
  o.nees = evaluate(estimate, reference, consistency).nees;
  std::printf("%s: %d of %d keyframes tracking within %.1f m, of %d judged (their reference agrees with their "
              "neighbours'); %d tracking, worst tracking pose %.3f m off; NEES within its 95 %% bound %.1f %% "
              "(mean %.2f, reference sigma %.2f m)\n",
              name.c_str(), o.within, o.keyframes, bound_for(name), o.judged, o.tracking, o.worst_tracked,
              100 * o.nees.within_95, o.nees.mean, consistency.reference_sigma);
  return o;
}

// What each shared sequence reaches with the defaults, of its keyframes whose reference agrees with
// its neighbours' (issue 35's goal is 99 %): KAIST03 21 of 21 here, the Livox Avia's narrow view 455
// of 457; Riverside02 154 of 162 (its reference agrees up to keyframe 166 and at a few after), with a
// margin for the search's work budget where the map is thin. Never a tracking pose more than 0.5 m
// off, on any sequence and any keyframe.
TEST(RealSequences, DefaultsTrackEveryKindOfSensorAndNeverReportAWrongPose) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const std::map<std::string, double> share = {{"mulran_kaist03", 0.99}, {"hku_mb_livox", 0.99}, {"mulran_riverside02", 0.9}};
  const testing::TempDir dir;
  int sequences = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data / "sequences")) {
    if (!std::filesystem::exists(entry.path() / "poses_kitti.txt")) continue;
    ++sequences;
    const Outcome o = localize_sequence(entry.path(), dir, true);
    const auto wanted = share.find(entry.path().filename().string());
    // A sequence added to the folder is held to the one promise every sequence keeps.
    if (wanted != share.end()) {
      EXPECT_GE(o.within, wanted->second * o.judged) << entry.path();
    }
    EXPECT_LE(o.worst_tracked, 0.5) << entry.path();
    // Its covariance, with the reference's own 2 cm, holds the error (KAIST03 100 %, Livox 99.3 %,
    // Riverside02 97.5 % within the 95 % bound here; issue 37 asks 85 %).
    EXPECT_GE(o.nees.within_95, 0.85) << entry.path();
  }
  EXPECT_GT(sequences, 0);
}

// The same promises on the simulator's sequences, which need no ../shared: keyframes of the demo
// route (`ndtloc sim sequence`) by each spinning sensor model, with 2 cm range noise, a tenth of the
// returns lost and mixed pixels at depth edges. The route's last ~9 % cross the empty field in the
// south-east, where nothing upright pins the pose and lost is right: 88 % within 0.1 m (today VLP-16
// 354 and VLP-32C 356 of 391), never a tracking pose more than 0.5 m off.
TEST(SimulatedSequences, DefaultsTrackEachSpinningSensorAndNeverReportAWrongPose) {
  const testing::TempDir dir;
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  for (const char* sensor : {"vlp16", "vlp32c"}) {
    const std::filesystem::path seq = dir.file(sensor);
    const auto made = testing::run_command(cli("sim sequence --quiet --world " + demo + "world.yaml --route " + demo +
                                               "route.yaml --sensor " + sensor +
                                               " --noise 0.02 --dropout 0.1 --beam-divergence 3 --out " + seq.string()));
    ASSERT_EQ(made.status, 0) << made.out;
    const Outcome o = localize_sequence(seq, dir, false);
    EXPECT_GE(o.within, 0.88 * o.keyframes) << sensor;
    EXPECT_LE(o.worst_tracked, 0.5) << sensor;
    // A covariance consistent with the error (issue 37: 90-99 % within its 95 % bound; VLP-16 97.7 %,
    // VLP-32C 93.8 % here; the Laplace approximation alone 73 % and 44 %).
    EXPECT_GE(o.nees.within_95, 0.90) << sensor;
    EXPECT_LE(o.nees.within_95, 0.99) << sensor;
    EXPECT_NE(o.said.find("NDT resolution and scan leaf 1 m"), std::string::npos) << o.said.substr(0, 2000);
  }
}

// Indoors the scale follows the data: a VLP-16 a metre above the floor through the flat of
// maps/indoor (three rooms, 20 m x 12 m), its map at a 0.2 m leaf, localized with no configuration.
// Its scans reach ~12 m, so the NDT works at what the map carries, 0.5 m: every keyframe within
// 2 cm here (at the outdoor 1 m, two tracking poses were 0.18 and 0.24 m off).
TEST(SimulatedSequences, IndoorsTheScaleFollowsTheScanAndTheMap) {
  const testing::TempDir dir;
  const std::string indoor = std::string(NDTLOC_SOURCE_DIR) + "/maps/indoor/";
  const std::filesystem::path seq = dir.file("indoor");
  const auto made = testing::run_command(cli("sim sequence --quiet --world " + indoor + "world.yaml --route " + indoor +
                                             "route.yaml --sensor vlp16 --mount 0 0 1 0 0 0 --every 0.5 --noise 0.02 "
                                             "--dropout 0.1 --beam-divergence 3 --out " + seq.string()));
  ASSERT_EQ(made.status, 0) << made.out;
  const Outcome o = localize_sequence(seq, dir, false);
  EXPECT_NE(o.said.find("NDT resolution and scan leaf 0.5 m"), std::string::npos) << o.said.substr(0, 2000);
  EXPECT_GE(o.within, 0.95 * o.keyframes);
  EXPECT_LE(o.worst_tracked, 0.1);
  EXPECT_GE(o.nees.within_95, 0.90);  // 52 of 52 here: too few to ask for misses
}

// The global search with no prior at all (the whole map, every heading), as `ndtloc globalize` runs
// it, on each odd keyframe of KAIST03: none of them is in the map (their even neighbours are). Each
// must be found within 0.5 m and 2 degrees of its reference, or refused - never a wrong pose accepted.
TEST(RealSequences, TheGlobalSearchFindsKeyframesLeftOutOfTheMap) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const std::filesystem::path seq = data / "sequences" / "mulran_kaist03";
  if (!std::filesystem::exists(seq / "poses_kitti.txt")) GTEST_SKIP() << seq << " is absent";
  const testing::TempDir dir;
  const std::string map = build_map(seq, dir);
  const Trajectory reference = io::read_kitti_poses((seq / "poses_kitti.txt").string(), io::read_times((seq / "times.txt").string()));
  int asked = 0, found = 0;
  for (std::size_t k = 1; k < reference.poses.size(); k += 2) {
    char scan[32];
    std::snprintf(scan, sizeof scan, "%06zu.pcd", k);
    const auto r = testing::run_command(cli("globalize --json --budget-ms 0 --map " + map + " --scan " + (seq / "scans" / scan).string()));
    ASSERT_EQ(r.status, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ++asked;
    if (!j["accepted"].get<bool>()) continue;
    const auto& t = j["hypotheses"][0]["transform"];
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = t[static_cast<std::size_t>(i)].get<double>();
    const Eigen::Isometry3d truth = reference.poses[k].pose;
    const double off = (m.block<2, 1>(0, 3) - truth.translation().head<2>()).norm();
    const double turned = std::abs(std::remainder(std::atan2(m(1, 0), m(0, 0)) - std::atan2(truth(1, 0), truth(0, 0)), 2 * M_PI));
    EXPECT_LE(off, 0.5) << scan << ": accepted " << off << " m off";
    EXPECT_LE(turned, 2 * M_PI / 180) << scan << ": accepted " << turned * 180 / M_PI << " deg off";
    found += off <= 0.5 && turned <= 2 * M_PI / 180;
  }
  std::printf("mulran_kaist03: the global search found %d of %d keyframes left out of the map\n", found, asked);
  EXPECT_GE(found, 0.9 * asked);
}

}  // namespace
}  // namespace ndtloc
