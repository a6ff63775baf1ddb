// The viewer under load, against itself without clients in the same run: what publishing costs the
// publisher (the daemon's bridge thread) and what clients get, with 0 or 5 WebSocket clients of which
// one reads a message a second. Frames at 20 Hz of a 60 KB scan (latest-only), a pose and a status
// (in order), 5 s a run.
//   viewer_load/0, viewer_load/5: publish_p99_us, publish_max_us; per fast client the share of the
//   poses it got (fast_pose_share) and clouds a second; the slow client's messages and whether it was
//   closed for not reading (slow_closed).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "ndtloc/viewer/foxglove.hpp"
#include "ndtloc/viewer/viewer_server.hpp"

namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// A client subscribed to every channel, reading as fast as it can or one message every `pause`.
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
        net::connect(ws.next_layer(), r.resolve("127.0.0.1", std::to_string(port)));
        ws.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
          req.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
        }));
        ws.handshake("127.0.0.1", "/");
        nlohmann::json subs = nlohmann::json::array();
        for (int i = 0; i < 2;) {  // serverInfo, advertise
          beast::flat_buffer b;
          ws.read(b);
          const auto j = nlohmann::json::parse(beast::buffers_to_string(b.data()));
          if (j["op"] == "advertise")
            for (const auto& c : j["channels"]) subs.push_back({{"id", c["id"]}, {"channelId", c["id"]}});
          ++i;
        }
        ws.write(net::buffer(nlohmann::json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()));
        while (!stop) {
          beast::flat_buffer b;
          ws.read(b);
          const auto* p = static_cast<const std::uint8_t*>(b.data().data());
          if (!ws.got_text() && b.size() >= 5 && p[0] == 1) {
            const std::uint32_t sub = p[1] | (p[2] << 8) | (p[3] << 16) | (static_cast<std::uint32_t>(p[4]) << 24);
            (sub == 0 ? clouds : sub == 1 ? poses : other)++;
          }
          if (pause.count() > 0) std::this_thread::sleep_for(pause);
        }
      } catch (const std::exception&) {
        closed = true;
      }
    });
  }
};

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
      for (const auto [channel, payload] : {std::pair{cloud, scan}, std::pair{pose, small}, std::pair{status, small}}) {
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

}  // namespace
