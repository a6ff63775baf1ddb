// ndtloc view: the browser viewer (and Foxglove's WebSocket) on one port until stopped, for a
// running graph (subscribing over DDS to what the daemon or the node processes publish: /map,
// /scan_matched_pointcloud, /localized_pose, /ndt_status, /tf, ...) or for a recording of one
// (`ndtloc bag record` of those topics), played into the viewer at its pace with no DDS at all, so
// that viewing a recording never reaches a graph running beside it.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "progress.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/runtime/bag_player.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/viewer/dds_bridge.hpp"
#include "ndtloc/viewer/viewer_server.hpp"

namespace ndtloc::tools {
namespace {

struct ViewArgs {
  std::string listen = "127.0.0.1:8765";
  viewer::BridgeOptions bridge;
  double seconds = 0;
  std::string recording;
  double rate = 1.0;
  bool loop = false;
};

// Plays the recording into the bridge on its own thread; the viewer keeps what it showed last
// after the end.
class RecordingPlayer {
 public:
  RecordingPlayer(const ViewArgs& a, io::BagSummary summary, viewer::DdsBridge& bridge) : summary_(std::move(summary)) {
    runtime::BagPlayOptions o;
    o.path = a.recording, o.rate = a.rate, o.loop = a.loop, o.discovery_wait_s = 0;
    thread_ = std::thread([this, o, &bridge] {
      Progress progress("ndtloc view: playing", false);
      std::uint64_t delivered = 0;
      const runtime::SinkFor into_viewer = [&](const io::BagTopic& t, const std::string& type, std::string& why_not) -> runtime::CdrSink {
        if (!bridge.shows(t.name, type)) {
          why_not = "not a topic of this type the viewer shows";
          return {};
        }
        return [&, name = t.name](std::span<const std::byte> cdr) {
          progress.update(static_cast<double>(++delivered), o.loop ? 0 : static_cast<double>(summary_.messages), "messages");
          return bridge.deliver(name, cdr);
        };
      };
      try {
        report_ = runtime::pace_bag(o, into_viewer, [this] { return stop_.load() || runtime::stop_requested().load(); });
      } catch (const std::exception& e) {
        std::fprintf(stderr, "ndtloc view: %s\n", e.what());
      }
      done_ = true;
    });
  }
  ~RecordingPlayer() {
    stop_ = true;
    thread_.join();
  }
  bool done() const { return done_; }
  // After done(): what was played and what was not.
  void print() const {
    for (const auto& t : report_.skipped_topics) std::fprintf(stderr, "ndtloc view: not shown: %s\n", t.c_str());
    std::fprintf(stderr, "ndtloc view: played %llu messages of %llu (%llu not decodable)\n",
                 static_cast<unsigned long long>(report_.played), static_cast<unsigned long long>(summary_.messages),
                 static_cast<unsigned long long>(report_.refused));
    if (report_.played == 0)
      std::fprintf(stderr, "ndtloc view: the recording has none of the viewer's topics (record a run's /map, "
                           "/scan_matched_pointcloud, /localized_pose, /ndt_status and /tf with `ndtloc bag record`, "
                           "or run the daemon on a sensor recording with the viewer on)\n");
  }

 private:
  io::BagSummary summary_;
  runtime::BagPlayReport report_;
  std::atomic<bool> stop_{false}, done_{false};
  std::thread thread_;
};

int run_view(const ViewArgs& a) {
  runtime::install_stop_handlers();
  io::BagSummary summary;  // opened first: a recording that does not open is said before anything starts
  if (!a.recording.empty()) summary = io::open_bag(a.recording)->summary();
  viewer::ViewerOptions o;
  o.listen = a.listen;
  viewer::ViewerServer server(o);
  std::unique_ptr<transport::Participant> participant;
  std::unique_ptr<viewer::DdsBridge> bridge;
  if (a.recording.empty()) {
    participant = std::make_unique<transport::Participant>(transport::ParticipantOptions::from_environment("ndtloc_view"));
    bridge = std::make_unique<viewer::DdsBridge>(*participant, server, viewer::viewer_topics(), a.bridge);
  } else {
    bridge = std::make_unique<viewer::DdsBridge>(server, viewer::viewer_topics(), a.bridge);
  }
  const std::string host = a.listen.substr(0, a.listen.rfind(':'));
  std::fprintf(stderr, "ndtloc view: http://%s:%u/ (Foxglove: ws://%s:%u)\n", host.c_str(), server.port(), host.c_str(),
               server.port());
  std::unique_ptr<RecordingPlayer> player;
  if (!a.recording.empty()) player = std::make_unique<RecordingPlayer>(a, std::move(summary), *bridge);
  bool said = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.seconds);
  while (!runtime::stop_requested() && (a.seconds <= 0 || std::chrono::steady_clock::now() < until)) {
    if (player && player->done() && !said) player->print(), said = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (player && player->done() && !said) player->print();
  player.reset();
  const viewer::ViewerStatistics s = server.statistics();
  std::fprintf(stderr, "ndtloc view: %llu clients, %llu messages sent, %llu clouds skipped for slow clients\n",
               static_cast<unsigned long long>(s.connections), static_cast<unsigned long long>(s.messages_sent),
               static_cast<unsigned long long>(s.replaced));
  return 0;
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("view", "the browser viewer (and Foxglove's WebSocket) for a running graph over DDS, or for a recording");
  auto a = std::make_shared<ViewArgs>();
  cmd->add_option("recording", a->recording, "a .bag, .db3 or .mcap file or rosbag2 directory of a run's topics, "
                                             "played into the viewer (no DDS); none: the running graph over DDS");
  cmd->add_option("--listen", a->listen, "HOST:PORT to serve on (loopback unless opened: 0.0.0.0:8765)")->capture_default_str();
  cmd->add_option("--map-leaf", a->bridge.map_leaf, "/map thinned to one point a voxel of this edge, metres (0: as it is)")->capture_default_str();
  cmd->add_option("--score-resolution", a->bridge.score_resolution, "NDT voxel size the scan's points are scored at (0: no scores)")
      ->capture_default_str();
  cmd->add_option("--rate", a->rate, "a recording's pace, as a factor of its own (0: as fast as possible)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_flag("--loop", a->loop, "play the recording again from the start when it ends");
  cmd->add_option("--seconds", a->seconds, "stop after this long (0: until SIGINT)");
  cmd->callback([a] { std::exit(run_view(*a)); });
}

}  // namespace ndtloc::tools
