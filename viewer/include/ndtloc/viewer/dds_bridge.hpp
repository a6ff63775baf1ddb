// The viewer fed from DDS topics (the daemon's own participant, or `ndtloc view` on a running
// graph) or handed a recording's messages (`ndtloc view RECORDING`): each message taken is kept (the latest for clouds, in order for the rest)
// and encoded, thinned or scored on the bridge's own thread, never on the publisher's. What goes to
// the viewer is our CDR as on DDS, except /map (thinned to map_leaf before it is sent once) and the
// channel /ndtloc/scan_scores (the matched scan with each point's NDT score against the map).
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ndtloc/transport/participant.hpp"
#include "ndtloc/viewer/viewer_server.hpp"

namespace ndtloc::viewer {

struct BridgeTopic {
  std::string topic;      // ROS name
  std::string ros2_type;  // pkg/msg/Name, one of transport's messages
  bool droppable = false; // a slow client may get only the latest (clouds)
  bool latched = false;   // read TRANSIENT_LOCAL, and sent to late subscribers (/map)
};

// /map, /scan_matched_pointcloud, /localized_pose, /ndt_status, /tf, /diagnostics and
// /reference_pose (the ground truth, when the daemon has one).
std::vector<BridgeTopic> viewer_topics();

struct BridgeOptions {
  double map_leaf = 0.5;         // viewer.map_leaf: /map thinned to one point a voxel of this edge (0: as it is)
  double score_resolution = 1.0; // viewer.score_resolution: the NDT map the scan's points are scored in (0: no scores)
  std::size_t score_min_points = 3;    // a voxel of that map needs (colouring asks less than matching)
};

struct BridgeStatistics {
  std::uint64_t forwarded = 0, dropped = 0 /* kept only the latest, or the ordered queue was full */, undecodable = 0;
};

class DdsBridge {
 public:
  // Throws std::invalid_argument for a topic type transport does not have.
  DdsBridge(transport::Participant& participant, ViewerServer& server, std::vector<BridgeTopic> topics = viewer_topics(),
            BridgeOptions options = {});
  // No DDS: fed only by deliver().
  explicit DdsBridge(ViewerServer& server, std::vector<BridgeTopic> topics = viewer_topics(), BridgeOptions options = {});
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;
  BridgeStatistics statistics() const;
  // A message of one of the topics, as CDR, handled as if its reader had taken it (one caller at a
  // time). False for a topic not among them (nothing counted) or bytes that do not decode (counted
  // undecodable).
  bool deliver(const std::string& topic, std::span<const std::byte> cdr);
  bool shows(const std::string& topic, const std::string& ros2_type) const;  // one of the topics, of this type

 private:
  struct Impl;
  DdsBridge(transport::Participant* participant, ViewerServer& server, std::vector<BridgeTopic> topics, BridgeOptions options);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::viewer
