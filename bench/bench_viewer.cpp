// The viewer under load, against itself without clients in the same run: what publishing costs the
// publisher (the daemon's bridge thread) and what clients get, with 0 or 5 WebSocket clients of which
// one reads a message a second. Frames at 20 Hz of a 60 KB scan (latest-only), a pose and a status
// (in order), 5 s a run.
//   viewer_load/0, viewer_load/5: publish_p99_us, publish_max_us; per fast client the share of the
//   poses it got (fast_pose_share) and clouds a second; the slow client's messages and whether it was
//   closed for not reading (slow_closed).
//   localize_viewer/clients:0, /clients:5: the daemon itself at real time on 60 s of the VLP-32C demo drive
//   with the viewer on: its latency_median_ms / _p99_ms / _max_ms with no client and with 5 (one
//   slow), the worst fast client's share of the poses, the slow client's messages.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <optional>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "bench_support.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/viewer/foxglove.hpp"
#include "ndtloc/viewer/viewer_server.hpp"

namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// A client subscribed to every channel, reading as fast as it can or one message every `pause`;
// it counts the clouds, the poses (/localized_pose) and the rest it gets. Connecting is retried for
// 10 s (a daemon's server may still be starting).
struct LoadClient {
  std::atomic<std::size_t> clouds{0}, poses{0}, other{0};
  std::atomic<bool> closed{false};
  std::thread thread;

  LoadClient(std::uint16_t port, std::chrono::milliseconds pause, const std::atomic<bool>& stop) {
    thread = std::thread([this, port, pause, &stop] {
      try {
        net::io_context io;
        websocket::stream<tcp::socket> ws(io);
        tcp::resolver r(io);
        for (int attempt = 0;; ++attempt) {
          try {
            net::connect(ws.next_layer(), r.resolve("127.0.0.1", std::to_string(port)));
            break;
          } catch (const std::exception&) {
            if (attempt == 200 || stop) throw;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
          }
        }
        ws.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
          req.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
        }));
        ws.handshake("127.0.0.1", "/");
        nlohmann::json subs = nlohmann::json::array();
        std::map<std::uint32_t, char> kind;  // channel id -> 'c'loud, 'p'ose, 'o'ther
        for (int i = 0; i < 2;) {  // serverInfo, advertise
          beast::flat_buffer b;
          ws.read(b);
          const auto j = nlohmann::json::parse(beast::buffers_to_string(b.data()));
          if (j["op"] == "advertise")
            for (const auto& c : j["channels"]) {
              subs.push_back({{"id", c["id"]}, {"channelId", c["id"]}});
              kind[c["id"]] = c["topic"] == "/localized_pose"                 ? 'p'
                              : c["schemaName"] == "sensor_msgs/msg/PointCloud2" ? 'c'
                                                                                 : 'o';
            }
          ++i;
        }
        ws.write(net::buffer(nlohmann::json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()));
        while (!stop) {
          beast::flat_buffer b;
          ws.read(b);
          const auto* p = static_cast<const std::uint8_t*>(b.data().data());
          if (!ws.got_text() && b.size() >= 5 && p[0] == 1) {
            const std::uint32_t sub = p[1] | (p[2] << 8) | (p[3] << 16) | (static_cast<std::uint32_t>(p[4]) << 24);
            const char k = kind.count(sub) ? kind[sub] : 'o';
            (k == 'c' ? clouds : k == 'p' ? poses : other)++;
          }
          if (pause.count() > 0) std::this_thread::sleep_for(pause);
        }
      } catch (const std::exception&) {
        closed = true;
      }
    });
  }
};

// A port free now on loopback (for a server that is told its port).
std::uint16_t free_port() {
  net::io_context io;
  tcp::acceptor a(io, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  return a.local_endpoint().port();
}

void viewer_load(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  ndtloc::viewer::ViewerOptions o;
  o.listen = "127.0.0.1:0";
  o.log = false;
  std::optional<ndtloc::viewer::ViewerServer> server_holder(std::in_place, o);
  ndtloc::viewer::ViewerServer& server = *server_holder;
  const auto cloud = server.advertise("/scan_matched_pointcloud", "sensor_msgs/msg/PointCloud2", "", true, false);
  const auto pose = server.advertise("/localized_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", "", false, false);
  const auto status = server.advertise("/ndt_status", "diagnostic_msgs/msg/DiagnosticArray", "", false, false);
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<LoadClient>> load;
  for (int i = 0; i < clients; ++i)
    load.push_back(std::make_unique<LoadClient>(server.port(), std::chrono::milliseconds(i == 0 ? 1000 : 0), stop));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // connected and subscribed

  auto scan = std::make_shared<const std::vector<std::byte>>(60'000, std::byte{1});
  auto small = std::make_shared<const std::vector<std::byte>>(400, std::byte{2});
  std::vector<double> us;
  const int frames = 100;  // 5 s at 20 Hz
  for (auto _ : state) {
    us.clear();
    for (int f = 0; f < frames; ++f) {
      const auto next = Clock::now() + std::chrono::milliseconds(50);
      for (const auto& [channel, payload] : {std::pair{cloud, scan}, std::pair{pose, small}, std::pair{status, small}}) {
        const auto t0 = Clock::now();
        server.publish(channel, payload, static_cast<std::uint64_t>(f));
        us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      }
      std::this_thread::sleep_until(next);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last ones delivered
  stop = true;
  std::sort(us.begin(), us.end());
  state.counters["publish_p99_us"] = us[us.size() * 99 / 100];
  state.counters["publish_max_us"] = us.back();
  if (clients > 1) {
    double share = 1, clouds = 0;
    for (int i = 1; i < clients; ++i) {
      share = std::min(share, static_cast<double>(load[static_cast<std::size_t>(i)]->poses) / frames / static_cast<double>(state.iterations()));
      clouds += static_cast<double>(load[static_cast<std::size_t>(i)]->clouds);
    }
    state.counters["fast_pose_share"] = share;  // the worst fast client's
    state.counters["fast_clouds_per_s"] = clouds / (clients - 1) / (frames * 0.05 * static_cast<double>(state.iterations()));
    state.counters["slow_messages"] = static_cast<double>(load[0]->poses + load[0]->clouds + load[0]->other);
  }
  state.counters["slow_closed"] = static_cast<double>(server.statistics().closed_not_reading);
  state.counters["clouds_skipped"] = static_cast<double>(server.statistics().replaced);
  server_holder.reset();  // closes the clients' connections: their reads end
  for (auto& c : load) c->thread.join();
}
BENCHMARK(viewer_load)->Arg(0)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The daemon on 60 s of the VLP-32C demo drive at real time over DDS with the viewer on, against itself with
// no clients in the same run: its own latency (a scan's last packet to its pose published), with 0 or
// 5 clients subscribed to everything (one reading a message a second). Run with
// --benchmark_enable_random_interleaving=true --benchmark_repetitions=N to alternate them.
void localize_viewer(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  const ndtloc::bench::DemoDrive& drive = ndtloc::bench::demo_drive("vlp32c", 60);  // 600 scans: a p99 of 6
  if (drive.config.empty()) return state.SkipWithError("the demo drive could not be simulated");
  ndtloc::runtime::RunConfig config = ndtloc::runtime::read_run_config(drive.config);
  config.speed = 1.0, config.dds = true, config.node_name = "ndtloc_bench";
  config.viewer = true;
  ndtloc::runtime::DaemonSummary summary;
  std::vector<std::unique_ptr<LoadClient>> load;
  std::size_t worst_poses = 0;
  for (auto _ : state) {
    const std::uint16_t port = free_port();
    config.viewer_listen = "127.0.0.1:" + std::to_string(port);
    std::atomic<bool> stop{false};
    {
      ndtloc::runtime::Daemon daemon(config);
      for (int i = 0; i < clients; ++i)
        load.push_back(std::make_unique<LoadClient>(port, std::chrono::milliseconds(i == 0 ? 1000 : 0), stop));
      std::this_thread::sleep_for(std::chrono::milliseconds(500));  // connected and subscribed
      const std::atomic<bool> never{false};
      summary = daemon.run(never);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last ones delivered
      stop = true;
    }  // the daemon's server closes the connections: the clients' reads end
    worst_poses = summary.processed;
    for (std::size_t i = 1; i < load.size(); ++i) worst_poses = std::min(worst_poses, load[i]->poses.load());
    for (auto& c : load) c->thread.join();
  }
  state.counters["scans"] = static_cast<double>(summary.processed);
  state.counters["latency_median_ms"] = summary.latency_ms.median;
  state.counters["latency_p99_ms"] = summary.latency_ms.p99;
  state.counters["latency_max_ms"] = summary.latency_ms.max;
  state.counters["dropped"] = static_cast<double>(summary.dropped);
  state.counters["late"] = static_cast<double>(summary.late);
  if (clients > 1) {
    state.counters["fast_pose_share"] = static_cast<double>(worst_poses) / static_cast<double>(std::max<std::uint64_t>(summary.processed, 1));
    state.counters["slow_messages"] = static_cast<double>(load[0]->poses + load[0]->clouds + load[0]->other);
  }
}
BENCHMARK(localize_viewer)->ArgName("clients")->Arg(0)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
