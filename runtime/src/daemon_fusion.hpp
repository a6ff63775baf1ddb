// The daemon's fusion section (private to runtime): robot_localization filters in the daemon's
// process, fed by its own NDT pose (good matches with their Laplace covariance; the first one sets
// the pose, as /set_pose would) and by its odometry and IMU sources.
//   Replaying (pcap, scans, bag): on the data clock. Each scan's stamp moves the clock; the
//     recorded odometry, IMU and bag topics are fed up to each tick of the filters' `frequency`, the
//     odom instances tick before the map instances, whose odom -> base_link is theirs. The same run
//     gives the same estimates at any speed.
//   Live (udp, topic): FusionNodes on the wall clock, inputs from DDS, the NDT pose handed over.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ndtloc/runtime/daemon.hpp"
#include "ndtloc/runtime/matcher_session.hpp"
#include "ndtloc/runtime/recorded_fusion.hpp"
#include "ndtloc/runtime/run_config.hpp"

namespace ndtloc::transport {
class Participant;
}

namespace ndtloc::runtime {

class DaemonFusion {
 public:
  // `statics`: the fixed frames the daemon knows (the mount, a URDF's joints). Throws
  // std::runtime_error naming the filter and the input whose topic the daemon cannot feed.
  DaemonFusion(const RunConfig& config, transport::Participant* participant, std::vector<StaticTransform> statics);
  ~DaemonFusion();
  DaemonFusion(const DaemonFusion&) = delete;
  DaemonFusion& operator=(const DaemonFusion&) = delete;

  // Whether some filter publishes TF (then the matcher publishes none: the frames are the filters').
  static bool publishes_tf(const RunConfig& config);

  // The matcher's thread, after each scan.
  void on_scan(const ScanRecord& r);
  std::vector<FusionSummary> summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::runtime
