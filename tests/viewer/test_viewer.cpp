// The viewer's server as a Foxglove client and a browser meet it: the foxglove.websocket.v1 messages,
// the page over HTTP, subscriptions and latched channels, the per-client queues (clouds latest-only,
// poses in order, a client that does not read closed without holding up the others), bad input,
// and a pose from DDS arriving as the same CDR bytes.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/time.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/viewer/dds_bridge.hpp"
#include "ndtloc/viewer/foxglove.hpp"
#include "ndtloc/viewer/send_queue.hpp"
#include "ndtloc/viewer/viewer_server.hpp"
#include "../transport/dds_test_support.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;
namespace fg = viewer::foxglove;

std::shared_ptr<const std::vector<std::byte>> bytes(std::initializer_list<int> b) {
  auto v = std::make_shared<std::vector<std::byte>>();
  for (int x : b) v->push_back(static_cast<std::byte>(x));
  return v;
}

TEST(Foxglove, ServerMessagesAreTheSpecs) {
  const std::string caps[] = {"time"};
  const json info = json::parse(fg::server_info("ndtloc", caps, "s1"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "ndtloc");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"cdr"}));
  fg::Channel c{7, "/localized_pose", "cdr", "geometry_msgs/msg/PoseWithCovarianceStamped", "std_msgs/Header header\n", "ros2msg"};
  const json adv = json::parse(fg::advertise(std::span<const fg::Channel>(&c, 1)));
  EXPECT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"][0], (json{{"id", 7}, {"topic", "/localized_pose"}, {"encoding", "cdr"},
                                      {"schemaName", "geometry_msgs/msg/PoseWithCovarianceStamped"},
                                      {"schema", "std_msgs/Header header\n"}, {"schemaEncoding", "ros2msg"}}));
  const std::uint32_t ids[] = {3};
  EXPECT_EQ(json::parse(fg::unadvertise(ids)), (json{{"op", "unadvertise"}, {"channelIds", {3}}}));
  EXPECT_EQ(json::parse(fg::status(fg::StatusLevel::Warning, "w")), (json{{"op", "status"}, {"level", 1}, {"message", "w"}}));
  const auto h = fg::message_data_header(0x01020304u, 0x1122334455667788ull);
  const std::array<std::byte, 13> expected{std::byte{1},    std::byte{4},    std::byte{3},    std::byte{2},    std::byte{1},
                                           std::byte{0x88}, std::byte{0x77}, std::byte{0x66}, std::byte{0x55}, std::byte{0x44},
                                           std::byte{0x33}, std::byte{0x22}, std::byte{0x11}};
  EXPECT_EQ(h, expected);
  EXPECT_EQ(fg::time_frame(1)[0], std::byte{2});
  EXPECT_EQ(fg::time_frame(1)[1], std::byte{1});
}

TEST(Foxglove, ClientMessagesParseOrSayWhy) {
  std::string error;
  const auto s = fg::parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":4},{"id":2,"channelId":0}]})", error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(std::get<fg::Subscribe>(*s).subscriptions, (std::vector<fg::Subscription>{{1, 4}, {2, 0}}));
  const auto u = fg::parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[1,2]})", error);
  ASSERT_TRUE(u);
  EXPECT_EQ(std::get<fg::Unsubscribe>(*u).subscription_ids, (std::vector<std::uint32_t>{1, 2}));
  const auto other = fg::parse_client_message(R"({"op":"advertise","channels":[]})", error);
  ASSERT_TRUE(other);
  EXPECT_EQ(std::get<fg::UnknownOp>(*other).op, "advertise");
  const std::pair<const char*, const char*> bad[] = {
      {"{not json", "not JSON"},
      {"[1,2]", "not a JSON object"},
      {R"({"subscriptions":[]})", "no 'op' string"},
      {R"({"op":"subscribe"})", "no 'subscriptions' array"},
      {R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":0}]})", "'id' is not an unsigned 32-bit integer"},
      {R"({"op":"subscribe","subscriptions":[{"id":1}]})", "'channelId' is not"},
      {R"({"op":"subscribe","subscriptions":[{"id":5000000000,"channelId":1}]})", "'id' is not"},
      {R"({"op":"unsubscribe","subscriptionIds":["x"]})", "not an unsigned 32-bit integer"},
  };
  for (const auto& [text, why] : bad) {
    error.clear();
    EXPECT_FALSE(fg::parse_client_message(text, error)) << text;
    EXPECT_NE(error.find(why), std::string::npos) << text << ": " << error;
  }
}

TEST(SendQueue, CloudsAreLatestOnlyAndTheRestInOrderFirst) {
  using viewer::Outgoing;
  viewer::SendQueue q(3);
  auto data = [](std::uint32_t sub, std::uint64_t stamp) { return Outgoing{Outgoing::Kind::Data, sub, stamp, nullptr}; };
  EXPECT_TRUE(q.push(data(1, 10), true));   // a cloud
  EXPECT_TRUE(q.push(data(1, 11), true));   // replaces it
  EXPECT_TRUE(q.push(data(2, 20), false));  // a pose
  EXPECT_TRUE(q.push(data(3, 30), true));   // another cloud channel
  EXPECT_TRUE(q.push(data(2, 21), false));
  EXPECT_EQ(q.replaced(), 1u);
  std::vector<std::uint64_t> order;
  while (auto m = q.pop()) order.push_back(m->stamp_ns);
  EXPECT_EQ(order, (std::vector<std::uint64_t>{20, 21, 11, 30}));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(q.push(data(2, i), false));
  EXPECT_FALSE(q.push(data(2, 9), false));  // not reading
  EXPECT_TRUE(q.push(data(1, 1), true));    // clouds are still only replaced
  q.forget(2);
  EXPECT_EQ(q.ordered(), 0u);
  EXPECT_EQ(q.pop()->subscription, 1u);
  EXPECT_TRUE(q.empty());
}

// A foxglove.websocket.v1 client, as Foxglove would connect.
struct Client {
  net::io_context io;
  websocket::stream<tcp::socket> ws{io};
  explicit Client(std::uint16_t port, const std::string& protocol = std::string(fg::kSubprotocol)) {
    tcp::resolver r(io);
    net::connect(ws.next_layer(), r.resolve("127.0.0.1", std::to_string(port)));
    ws.set_option(websocket::stream_base::decorator([protocol](websocket::request_type& req) {
      if (!protocol.empty()) req.set(http::field::sec_websocket_protocol, protocol);
    }));
    // A read that waits 20 s fails the test instead of hanging it (a frame the server never sends).
    const timeval limit{20, 0};
    ::setsockopt(ws.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
    websocket::response_type response;
    ws.handshake(response, "127.0.0.1", "/");
    const auto p = response[http::field::sec_websocket_protocol];
    accepted_protocol.assign(p.data(), p.size());
  }
  // The next message: text as JSON, or the binary bytes.
  std::variant<json, std::vector<std::byte>> next() {
    beast::flat_buffer b;
    ws.read(b);
    const auto* p = static_cast<const std::byte*>(b.data().data());
    if (ws.got_text()) return json::parse(beast::buffers_to_string(b.data()));
    return std::vector<std::byte>(p, p + b.size());
  }
  json next_json() {
    for (;;) {
      auto m = next();
      if (auto* j = std::get_if<json>(&m)) return *j;
    }
  }
  // The next message data frame (time frames skipped).
  std::vector<std::byte> next_data() {
    for (;;) {
      auto m = next();
      if (auto* b = std::get_if<std::vector<std::byte>>(&m); b && !b->empty() && (*b)[0] == std::byte{1}) return *b;
    }
  }
  void send(const json& j) { ws.text(true), ws.write(net::buffer(j.dump())); }
  std::string accepted_protocol;
};

std::uint32_t u32_at(const std::vector<std::byte>& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<std::uint32_t>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

viewer::ViewerOptions test_options() {
  viewer::ViewerOptions o;
  o.listen = "127.0.0.1:0";
  o.log = false;
  return o;
}

TEST(ViewerServer, AFoxgloveClientSubscribesAndGetsTheBytes) {
  viewer::ViewerServer server(test_options());
  const std::uint32_t map = server.advertise("/map", "sensor_msgs/msg/PointCloud2", "def", true, true);
  const std::uint32_t pose = server.advertise("/localized_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", "def", false, false);
  server.publish(map, bytes({0, 1, 0, 0, 42}), 5);  // latched: a subscriber who comes later gets it

  Client c(server.port());
  EXPECT_EQ(c.accepted_protocol, fg::kSubprotocol);
  const json info = c.next_json();
  EXPECT_EQ(info["op"], "serverInfo");
  const json adv = c.next_json();
  ASSERT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][1]["topic"], "/localized_pose");
  EXPECT_EQ(adv["channels"][1]["schemaEncoding"], "ros2msg");

  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 10}, {"channelId", map}}, {{"id", 11}, {"channelId", pose}}}}});
  const auto latched = c.next_data();
  EXPECT_EQ(u32_at(latched, 1), 10u);
  EXPECT_EQ(std::vector<std::byte>(latched.begin() + 13, latched.end()), *bytes({0, 1, 0, 0, 42}));
  std::this_thread::sleep_for(100ms);
  server.publish(pose, bytes({0, 1, 0, 0, 7, 8}), 0x0102030405060708ull);
  const auto frame = c.next_data();
  EXPECT_EQ(u32_at(frame, 1), 11u);
  EXPECT_EQ(u32_at(frame, 5), 0x05060708u);
  EXPECT_EQ(u32_at(frame, 9), 0x01020304u);
  EXPECT_EQ(std::vector<std::byte>(frame.begin() + 13, frame.end()), *bytes({0, 1, 0, 0, 7, 8}));

  c.send({{"op", "unsubscribe"}, {"subscriptionIds", {11}}});
  std::this_thread::sleep_for(100ms);
  server.publish(pose, bytes({9}), 1);
  server.publish(map, bytes({0, 1, 0, 0, 43}), 2);
  EXPECT_EQ(u32_at(c.next_data(), 1), 10u);  // the pose no longer comes
  EXPECT_EQ(server.statistics().clients, 1u);
}

TEST(ViewerServer, ServesThePageAndRefusesOtherProtocols) {
  viewer::ViewerServer server(test_options());
  net::io_context io;
  auto get = [&](const std::string& target) {
    tcp::socket s(io);
    tcp::resolver r(io);
    net::connect(s, r.resolve("127.0.0.1", std::to_string(server.port())));
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, "127.0.0.1");
    http::write(s, req);
    beast::flat_buffer b;
    http::response<http::string_body> res;
    http::read(s, b, res);
    return res;
  };
  const auto page = get("/");
  EXPECT_EQ(page.result(), http::status::ok);
  EXPECT_NE(page.body().find("<title>ndtloc viewer</title>"), std::string::npos);
  EXPECT_NE(page.body().find("/viewer.js"), std::string::npos);
  const auto js = get("/viewer.js?v=1");
  EXPECT_EQ(js.result(), http::status::ok);
  EXPECT_EQ(std::string(js[http::field::content_type].data(), js[http::field::content_type].size()), "text/javascript; charset=utf-8");
  EXPECT_NE(js.body().find("foxglove.websocket.v1"), std::string::npos);
  EXPECT_EQ(get("/viewer.css").result(), http::status::ok);
  EXPECT_EQ(get("/../etc/passwd").result(), http::status::not_found);
  // Every file the page loads is ours: no address outside the server in it.
  EXPECT_EQ(page.body().find("http"), std::string::npos);
  EXPECT_EQ(js.body().find("https://"), std::string::npos);
  // A WebSocket without foxglove.websocket.v1 is refused.
  EXPECT_THROW(Client(server.port(), ""), beast::system_error);
  EXPECT_THROW(Client(server.port(), "some.other.protocol"), beast::system_error);
}

TEST(ViewerServer, BadInputIsIgnoredOrClosedAndTheServerGoesOn) {
  auto o = test_options();
  o.max_client_message = 4096;
  viewer::ViewerServer server(o);
  const std::uint32_t pose = server.advertise("/localized_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", "def", false, false);
  Client c(server.port());
  c.next_json(), c.next_json();  // serverInfo, advertise
  c.ws.text(true);
  c.ws.write(net::buffer(std::string("{not json")));
  json j = c.next_json();
  EXPECT_EQ(j["op"], "status");
  EXPECT_EQ(j["level"], 2);
  c.send({{"op", "getParameters"}, {"parameterNames", json::array()}});
  j = c.next_json();
  EXPECT_EQ(j["level"], 1);
  EXPECT_NE(j["message"].get<std::string>().find("getParameters"), std::string::npos);
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", 99}}}}});
  EXPECT_EQ(c.next_json()["level"], 2);  // no such channel
  c.ws.binary(true);
  const std::array<std::uint8_t, 5> publish{1, 0, 0, 0, 0};
  c.ws.write(net::buffer(publish));
  EXPECT_EQ(c.next_json()["level"], 1);  // client publishing is not offered
  // Still served.
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", pose}}}}});
  std::this_thread::sleep_for(100ms);
  server.publish(pose, bytes({0, 1, 0, 0, 1}), 1);
  EXPECT_EQ(u32_at(c.next_data(), 1), 1u);
  EXPECT_EQ(server.statistics().bad_messages, 4u);

  // A frame over the limit closes that client, not the server.
  c.ws.text(true);
  EXPECT_THROW(
      {
        c.ws.write(net::buffer(std::string(10000, 'x')));
        for (;;) c.next();
      },
      beast::system_error);
  Client d(server.port());
  EXPECT_EQ(d.next_json()["op"], "serverInfo");
}

TEST(ViewerServer, AClientThatDoesNotReadIsClosedAndHoldsUpNobody) {
  auto o = test_options();
  o.max_ordered = 50;
  viewer::ViewerServer server(o);
  const std::uint32_t cloud = server.advertise("/scan_matched_pointcloud", "sensor_msgs/msg/PointCloud2", "def", true, false);
  const std::uint32_t pose = server.advertise("/localized_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", "def", false, false);
  Client idle(server.port()), reader(server.port());
  for (auto* c : {&idle, &reader}) {
    c->next_json(), c->next_json();
    c->send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", cloud}}, {{"id", 2}, {"channelId", pose}}}}});
  }
  std::this_thread::sleep_for(200ms);
  // 1 MB clouds and small poses; `idle` never reads, `reader` takes everything.
  auto big = std::make_shared<std::vector<std::byte>>(1 << 20, std::byte{0});
  std::size_t poses = 0, clouds = 0;
  std::atomic<bool> done{false};
  std::thread take([&] {
    try {
      while (!done || poses < 200) {
        const auto f = reader.next_data();
        (u32_at(f, 1) == 2 ? poses : clouds)++;
        if (poses == 200) break;
      }
    } catch (const std::exception&) {
    }
  });
  // publish() only queues: had it waited for `idle`, this loop would never end.
  for (int i = 0; i < 200; ++i) {
    server.publish(cloud, big, static_cast<std::uint64_t>(i));
    server.publish(pose, bytes({0, 1, 0, 0, i & 0xff}), static_cast<std::uint64_t>(i));
    std::this_thread::sleep_for(2ms);
  }
  done = true;
  take.join();
  EXPECT_EQ(poses, 200u);          // every pose reached the client that reads
  EXPECT_GE(clouds, 1u);
  EXPECT_GT(server.statistics().replaced, 0u);  // clouds nobody took were replaced, not waited for
  for (int i = 0; i < 100 && server.statistics().closed_not_reading == 0; ++i) std::this_thread::sleep_for(50ms);
  EXPECT_EQ(server.statistics().closed_not_reading, 1u);
  EXPECT_EQ(server.statistics().clients, 1u);
}

// The serverInfo and the bridge's channels (its topics and the scores) a client is told of: topic -> id.
std::map<std::string, std::uint32_t> bridge_channels(Client& c) {
  c.next_json();
  std::map<std::string, std::uint32_t> ids;
  for (int i = 0; i < 10 && ids.size() < viewer::viewer_topics().size() + 1; ++i) {
    const json adv = c.next_json();
    for (const auto& ch : adv["channels"]) {
      EXPECT_FALSE(ch["schema"].get<std::string>().empty()) << ch["schemaName"];  // every type has its definition
      ids[ch["topic"]] = ch["id"];
    }
  }
  return ids;
}

TEST(ViewerServer, APoseFromDdsArrivesAsTheSameCdrBytes) {
  viewer::ViewerServer server(test_options());
  transport::Participant viewer_side(testing::loopback("viewer")), daemon(testing::loopback("daemon"));
  viewer::DdsBridge bridge(viewer_side, server);
  auto writer = daemon.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", transport::Qos::system_default());
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));

  Client c(server.port());
  const auto channels = bridge_channels(c);
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 3}, {"channelId", channels.at("/localized_pose")}}}}});
  std::this_thread::sleep_for(200ms);
  geometry_msgs::msg::PoseWithCovarianceStamped p;
  p.header().frame_id("map");
  p.header().stamp().sec(12);
  p.pose().pose().position().x(1.25);
  p.pose().pose().orientation().w(1);
  p.pose().covariance()[0] = 0.01;
  ASSERT_TRUE(writer.write(p));
  const auto frame = c.next_data();
  std::vector<std::byte> dds;
  transport::to_cdr(p, dds);
  EXPECT_EQ(u32_at(frame, 1), 3u);
  EXPECT_EQ(std::vector<std::byte>(frame.begin() + 13, frame.end()), dds);
  EXPECT_GE(bridge.statistics().forwarded, 1u);
}

// The bridge fed directly (no DDS): /map thinned to map_leaf once, the matched scan scored in the NDT
// map built from /map (points on the map score well, points far from it 0), and a burst of 300
// poses forwarded every one, in order, as the bytes delivered.
TEST(DdsBridge, ThinsTheMapScoresTheScanAndKeepsPosesInOrder) {
  viewer::ViewerServer server(test_options());
  viewer::BridgeOptions bo;
  bo.map_leaf = 1.0;
  bo.score_resolution = 1.0;
  viewer::DdsBridge bridge(server, viewer::viewer_topics(), bo);
  EXPECT_TRUE(bridge.shows("/localized_pose", "geometry_msgs/msg/PoseWithCovarianceStamped"));
  EXPECT_FALSE(bridge.shows("/localized_pose", "sensor_msgs/msg/PointCloud2"));
  Client c(server.port());
  const auto channels = bridge_channels(c);
  c.send({{"op", "subscribe"},
          {"subscriptions", {{{"id", 1}, {"channelId", channels.at("/map")}},
                             {{"id", 2}, {"channelId", channels.at("/ndtloc/scan_scores")}},
                             {{"id", 3}, {"channelId", channels.at("/localized_pose")}}}}});
  std::this_thread::sleep_for(200ms);

  const std::vector<Eigen::Vector3f> map = finite_points(testing::make_town_block_cloud());
  std::vector<Eigen::Vector3f> scan(map.begin(), map.begin() + 500);
  for (std::size_t i = 0; i < 100; ++i) scan.push_back(map[i * 7] + Eigen::Vector3f(0, 0, 60));  // far above
  std_msgs::msg::Header h;
  h.frame_id("map");
  std::vector<std::byte> cdr;
  transport::to_cdr(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(map), h), cdr);
  ASSERT_TRUE(bridge.deliver("/map", cdr));
  std::this_thread::sleep_for(300ms);  // the scoring map is built before the scan comes
  transport::to_cdr(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(scan), h), cdr);
  ASSERT_TRUE(bridge.deliver("/scan_matched_pointcloud", cdr));
  std::vector<std::vector<std::byte>> poses;
  for (int i = 0; i < 300; ++i) {
    geometry_msgs::msg::PoseWithCovarianceStamped p;
    p.header().frame_id("map");
    p.header().stamp(transport::to_time(i * 100'000'000LL));
    p.pose().pose().orientation().w(1);
    transport::to_cdr(p, poses.emplace_back());
    ASSERT_TRUE(bridge.deliver("/localized_pose", poses.back()));
  }
  EXPECT_FALSE(bridge.deliver("/not_shown", cdr));
  EXPECT_FALSE(bridge.deliver("/localized_pose", std::vector<std::byte>(3)));  // does not decode: counted

  const auto cloud_of = [](const std::vector<std::byte>& frame) {
    sensor_msgs::msg::PointCloud2 m;
    EXPECT_TRUE(transport::from_cdr(std::span<const std::byte>(frame).subspan(13), m));
    std::string error;
    auto cloud = transport::to_point_cloud(m, error);
    EXPECT_TRUE(cloud) << error;
    return cloud ? *cloud : PointCloud{};
  };
  std::optional<PointCloud> thinned, scored;
  std::vector<std::vector<std::byte>> received;
  while (!thinned || !scored || received.size() < poses.size()) {
    const auto f = c.next_data();
    const std::uint32_t sub = u32_at(f, 1);
    if (sub == 1) thinned = cloud_of(f);
    else if (sub == 2) scored = cloud_of(f);
    else received.emplace_back(f.begin() + 13, f.end());
  }
  EXPECT_EQ(received, poses);
  VoxelGridOptions v;
  v.leaf = Eigen::Vector3d::Constant(1.0);
  EXPECT_EQ(thinned->size(), voxel_grid(map, v).size());
  ASSERT_EQ(scored->size(), scan.size());
  const auto score = scored->column<float>("score");
  ASSERT_EQ(score.size(), scan.size());
  double on = 0;
  for (std::size_t i = 0; i < 500; ++i) on += score[i];
  EXPECT_GT(on / 500, 0.2);
  for (std::size_t i = 500; i < scan.size(); ++i) EXPECT_EQ(score[i], 0.f);
  EXPECT_EQ(bridge.statistics().undecodable, 1u);
  EXPECT_EQ(bridge.statistics().dropped, 0u);
}

// A compiled map's /map is one mean a voxel: in voxels as small as its own no voxel has the points
// for a Gaussian (there is nothing to score in); in voxels twice as large with 3 points enough (what
// the daemon asks of the bridge for a compiled map), the scan scores as on the points' map.
TEST(DdsBridge, AMapOfVoxelMeansIsScoredInVoxelsTwiceTheirSize) {
  NdtMapOptions level;
  level.resolution = 1.0;
  const NdtMap fine = NdtMap::build(finite_points(testing::make_town_block_cloud()), level);
  std::vector<Eigen::Vector3f> means;
  for (std::size_t i = 0; i < fine.size(); ++i) means.push_back(fine.voxel(i).mean.cast<float>());
  const std::vector<Eigen::Vector3f> scan(means.begin(), means.begin() + 500);
  const auto mean_score = [&](double resolution, std::size_t min_points) {
    viewer::ViewerServer server(test_options());
    viewer::BridgeOptions bo;
    bo.score_resolution = resolution, bo.score_min_points = min_points;
    viewer::DdsBridge bridge(server, viewer::viewer_topics(), bo);
    Client c(server.port());
    const auto channels = bridge_channels(c);
    c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 2}, {"channelId", channels.at("/ndtloc/scan_scores")}}}}});
    std::this_thread::sleep_for(200ms);
    std_msgs::msg::Header h;
    h.frame_id("map");
    std::vector<std::byte> cdr;
    transport::to_cdr(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(means), h), cdr);
    EXPECT_TRUE(bridge.deliver("/map", cdr));
    std::this_thread::sleep_for(300ms);
    transport::to_cdr(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(scan), h), cdr);
    EXPECT_TRUE(bridge.deliver("/scan_matched_pointcloud", cdr));
    const auto f = c.next_data();
    sensor_msgs::msg::PointCloud2 m;
    EXPECT_TRUE(transport::from_cdr(std::span<const std::byte>(f).subspan(13), m));
    std::string error;
    const auto cloud = transport::to_point_cloud(m, error);
    double sum = 0;
    for (float x : cloud->column<float>("score")) sum += x;
    return sum / static_cast<double>(scan.size());
  };
  EXPECT_TRUE(NdtMap::build(means, level).empty());
  EXPECT_GT(mean_score(2.0, 3), 0.2);
}

// `ndtloc view RECORDING`: a recording of a run's topics played into the viewer at its pace, no
// DDS; what the viewer does not show is said, the rest arrives as the recorded bytes.
TEST(ViewerCli, ARecordingPlaysIntoTheViewer) {
  testing::TempDir dir;
  const std::string path = dir.file("run.mcap");
  std::vector<std::vector<std::byte>> poses;
  {
    io::McapWriter w(path);
    const auto channel = [&](const char* topic, const char* type) {
      return w.add_channel({topic, type, io::msg::ros2msg_definition(type)});
    };
    const auto map = channel("/map", "sensor_msgs/msg/PointCloud2");
    const auto raw = channel("/velodyne_points", "sensor_msgs/msg/PointCloud2");
    const auto pose = channel("/localized_pose", "geometry_msgs/msg/PoseWithCovarianceStamped");
    std::vector<std::byte> cdr;
    std_msgs::msg::Header h;
    h.frame_id("map");
    transport::to_cdr(transport::to_point_cloud2(testing::make_town_block_cloud(), h), cdr);
    w.write(map, 1'000'000'000, 1'000'000'000, cdr);
    w.write(raw, 1'000'000'000, 1'000'000'000, cdr);
    // The poses come 3 s into the recording, when the test's client is surely subscribed.
    for (int i = 0; i < 20; ++i) {
      geometry_msgs::msg::PoseWithCovarianceStamped p;
      const std::int64_t t = 4'000'000'000 + i * 50'000'000;
      p.header().frame_id("map");
      p.header().stamp(transport::to_time(t));
      p.pose().pose().position().x(0.5 * i);
      p.pose().pose().orientation().w(1);
      transport::to_cdr(p, poses.emplace_back());
      w.write(pose, t, t, poses.back());
    }
    w.close();
  }
  std::uint16_t port = 0;
  {
    net::io_context io;
    tcp::acceptor a(io, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
    port = a.local_endpoint().port();
  }
  testing::CommandResult cli;
  std::thread view([&] {
    cli = testing::run_command(std::string(NDTLOC_CLI) + " view " + path + " --listen 127.0.0.1:" + std::to_string(port) +
                               " --seconds 8");
  });
  std::unique_ptr<Client> c;
  for (int i = 0; i < 100 && !c; ++i) {
    try {
      c = std::make_unique<Client>(port);
    } catch (const std::exception&) {
      std::this_thread::sleep_for(50ms);
    }
  }
  ASSERT_TRUE(c) << "ndtloc view did not listen";
  const auto channels = bridge_channels(*c);
  c->send({{"op", "subscribe"},
           {"subscriptions", {{{"id", 1}, {"channelId", channels.at("/map")}}, {{"id", 2}, {"channelId", channels.at("/localized_pose")}}}}});
  std::size_t maps = 0;
  std::vector<std::vector<std::byte>> received;
  while (received.size() < poses.size()) {
    const auto f = c->next_data();
    if (u32_at(f, 1) == 1) ++maps;
    else received.emplace_back(f.begin() + 13, f.end());
  }
  view.join();
  EXPECT_EQ(maps, 1u);
  EXPECT_EQ(received, poses);
  EXPECT_EQ(cli.status, 0) << cli.out;
  EXPECT_NE(cli.out.find("not shown: /velodyne_points"), std::string::npos) << cli.out;
  EXPECT_NE(cli.out.find("played 21 messages of 22"), std::string::npos) << cli.out;
}

}  // namespace
}  // namespace ndtloc
