// The demo town's drives for the localization benchmarks: simulated by the `ndtloc` command line
// into the scratch directory, once per run and sensor.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>

#include "bench_support.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "ndtloc/runtime/run_config.hpp"

namespace ndtloc::bench {
namespace {

bool run(const std::string& command) {
  if (std::system((command + " >/dev/null 2>&1").c_str()) == 0) return true;
  std::fprintf(stderr, "ndtloc_bench: failed: %s\n", command.c_str());
  return false;
}

}  // namespace

const DemoDrive& demo_drive(const std::string& sensor, double seconds) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, double>, DemoDrive> drives;
  std::lock_guard lock(mutex);
  DemoDrive& d = drives[{sensor, seconds}];
  if (!d.sensor.empty()) return d;
  d.sensor = sensor;
  const std::string name = seconds == 10 ? sensor : sensor + "_" + std::to_string(static_cast<int>(seconds)) + "s";
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  const std::string cli = NDTLOC_CLI;
  const std::filesystem::path dir = scratch_dir() / "demo";
  const std::string map = (dir / "map.pcd").string(), drive = (dir / name).string();
  std::filesystem::create_directories(dir);
  if (!std::filesystem::exists(map) &&
      !run(cli + " sim map --world " + demo + "world.yaml --spacing 0.2 --out " + map))
    return d;
  if (!run(cli + " sim drive --world " + demo + "world.yaml --route " + demo + "route.yaml --sensor " + sensor +
           " --duration " + std::to_string(seconds) + " --out " + drive))
    return d;
  const bool ouster = sensor.rfind("os", 0) == 0;
  d.config = (dir / (name + ".yaml")).string();
  std::ofstream(d.config) << "map: {pcd: map.pcd, resolution: 1.0}\n"
                          << "source: {type: pcap, pcap: " << name << "/packets.pcap, speed: 0"
                          << (ouster ? ", metadata: " + name + "/metadata.json" : std::string()) << "}\n"
                          << "frames: {extrinsics: " << name << "/extrinsics.yaml}\n"
                          << "ground_truth: " << name << "/ground_truth.tum\ninitial_pose: ground_truth\n"
                          << "odometry: {csv: " << name << "/odom.csv}\n"
                          << "filter: {leaf: 1.0, min_range: 2.0, max_range: 80}\n"
                          << "ndt: {threads: 2, max_iterations: 30}\n"
                          << "output: {print_scans: false}\ndds: {enabled: false}\n";
  d.map_pcd = map;
  d.seconds = seconds;
  return d;
}

const MatchSet& match_set(const std::string& sensor) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<MatchSet>> sets;
  const DemoDrive& drive = demo_drive(sensor);
  std::lock_guard lock(mutex);
  auto& set = sets[sensor];
  if (set) return *set;
  set = std::make_unique<MatchSet>();
  if (drive.config.empty()) return *set;
  const runtime::RunConfig config = runtime::read_run_config(drive.config);
  set->map_points = finite_points(io::read_pcd(drive.map_pcd));
  set->map = NdtMap::build(set->map_points, config.map);
  set->resolution = config.map.resolution;
  set->max_iterations = config.localizer.ndt.max_iterations;
  runtime::Daemon daemon(config);
  const std::atomic<bool> never{false};
  daemon.run(never, [&](const runtime::ScanRecord& r) {
    if (!r.good) return;
    set->scans.emplace_back(r.matched_points.begin(), r.matched_points.end());
    set->predictions.push_back(r.prediction);
    set->poses.push_back(r.pose);
  });
  return *set;
}

}  // namespace ndtloc::bench
