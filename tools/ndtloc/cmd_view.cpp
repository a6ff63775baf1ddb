// ndtloc view: the browser viewer for a running graph: subscribes over DDS to what the daemon or the
// node processes publish (/map, /scan_matched_pointcloud, /localized_pose, /ndt_status, /tf, ...)
// and serves the page and foxglove.websocket.v1 on one port until stopped. A recording is viewed by
// playing it (`ndtloc bag play FILE`) beside it.
#include <chrono>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/viewer/dds_bridge.hpp"
#include "ndtloc/viewer/viewer_server.hpp"

namespace ndtloc::tools {

void add_view_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("view", "the browser viewer (and Foxglove's WebSocket) for a running graph, over DDS");
  auto listen = std::make_shared<std::string>("127.0.0.1:8765");
  auto options = std::make_shared<viewer::BridgeOptions>();
  auto seconds = std::make_shared<double>(0);
  cmd->add_option("--listen", *listen, "HOST:PORT to serve on (loopback unless opened: 0.0.0.0:8765)")->capture_default_str();
  cmd->add_option("--map-leaf", options->map_leaf, "/map thinned to one point a voxel of this edge, metres (0: as it is)")->capture_default_str();
  cmd->add_option("--score-resolution", options->score_resolution, "NDT voxel size the scan's points are scored at (0: no scores)")
      ->capture_default_str();
  cmd->add_option("--seconds", *seconds, "stop after this long (0: until SIGINT)");
  cmd->callback([=] {
    runtime::install_stop_handlers();
    transport::Participant participant(transport::ParticipantOptions::from_environment("ndtloc_view"));
    viewer::ViewerOptions o;
    o.listen = *listen;
    viewer::ViewerServer server(o);
    viewer::DdsBridge bridge(participant, server, viewer::viewer_topics(), *options);
    std::fprintf(stderr, "ndtloc view: http://%s:%u/ (Foxglove: ws://%s:%u)\n", listen->substr(0, listen->rfind(':')).c_str(),
                 server.port(), listen->substr(0, listen->rfind(':')).c_str(), server.port());
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(*seconds);
    while (!runtime::stop_requested() && (*seconds <= 0 || std::chrono::steady_clock::now() < until))
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const viewer::ViewerStatistics s = server.statistics();
    std::fprintf(stderr, "ndtloc view: %llu clients, %llu messages sent, %llu clouds skipped for slow clients\n",
                 static_cast<unsigned long long>(s.connections), static_cast<unsigned long long>(s.messages_sent),
                 static_cast<unsigned long long>(s.replaced));
  });
}

}  // namespace ndtloc::tools
