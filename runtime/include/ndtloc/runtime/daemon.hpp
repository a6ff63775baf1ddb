// The real-time localization daemon (`ndtloc run`): packet source -> scan assembly -> deskew ->
// downsample -> predict -> NDT match -> publish, in one process without serialization between the
// stages. A receive thread feeds whole scans through a bounded queue to the matcher (this thread);
// results go out over DDS as a ROS 2 graph expects them (/localized_pose, /tf, /tf_static, /map,
// /downsampled_pointcloud, /scan_matched_pointcloud, /ndt_status).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/runtime/matcher_session.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/runtime/tile_loader.hpp"

namespace ndtloc::runtime {

// A filter of the fusion section, at the end of a run.
struct FusionSummary {
  std::string name, filter, world_frame, trajectory;  // filter: ekf | ukf
  std::uint64_t outputs = 0;                           // estimates published
  std::uint64_t trajectory_lost = 0;                   // estimates its trajectory file did not take
  std::string counts;                                  // each input's counts (counts_text)
};

struct DaemonSummary {
  std::uint64_t scans = 0;          // complete scans from the source
  std::uint64_t processed = 0, dropped = 0, late = 0;
  std::uint64_t good = 0, lost = 0, initializing = 0;
  std::uint64_t clock_jumps = 0;  // the clock went back (a looping recording): started again
  std::uint64_t trajectory_lost = 0;  // poses the trajectory file did not take (its disk full)
  std::uint64_t rejected_clouds = 0;  // topic source: clouds that did not convert or had no points
  std::map<std::string, std::uint64_t> skipped_packets;
  std::map<std::string, std::uint64_t> skipped_scans;  // by reason
  std::uint64_t rejected_transforms = 0;               // /tf, /tf_static entries refused (loops, NaN)
  // Scans whose handling failed after the source gave them (publishing, fusion, the caller's
  // on_scan): said once per distinct error, counted, and the next scan handled as usual.
  std::uint64_t failed_scans = 0;
  Statistics latency_ms;            // running: median and p99 within 0.5 %
  double max_tracked_error_m = 0;   // the worst error of a scan reported as good (with a ground truth)
  MonitorCounts monitors;           // the diagnostics' verdicts (matcher_diagnostics.hpp)
  double wall_s = 0, data_s = 0;    // time taken, and the span of the data
  // Keeping pace, in counts rather than seconds: the most scans the queue held at once, and how many
  // were matched after the source had delivered its last one (at most the queue and the one in hand
  // when the matcher keeps up with what it is given).
  std::uint64_t queue_high_water = 0, processed_after_source_end = 0;
  std::vector<FusionSummary> fusion;
  // A compiled map's tiles: the loader's counts, and the latency of the scans matched while a set
  // was put together.
  std::optional<TileLoaderStatistics> tiles;
  Statistics latency_while_tiles_load_ms;
};

class Daemon {
 public:
  // Loads the map and opens DDS. Throws std::runtime_error naming what could not be set up (the
  // map file, the capture, the participant); bad data later is counted, never thrown.
  explicit Daemon(RunConfig config);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Runs until the source ends (a capture) or `stop` becomes true. `on_scan` sees every processed
  // scan on the matcher's thread, after its results went out.
  DaemonSummary run(const std::atomic<bool>& stop, const std::function<void(const ScanRecord&)>& on_scan = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::runtime
