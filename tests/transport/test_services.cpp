// ROS 2 services over Fast DDS as rmw_fastrtps lays them out: rq/ and rr/ topics, the request
// naming the client's reply reader in its related sample identity, the reply carrying the request's
// identity. Our client against our server, and each of them against a bare DDS peer that follows
// rmw_fastrtps' rules (what an rclcpp node on Fast DDS does on the wire).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "dds_test_support.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/services.hpp"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;
using testing::loopback;
using transport::Participant;
using transport::Qos;
using transport::ReceiveInfo;
using transport::SampleId;
using Request = autoware_map_msgs::srv::GetDifferentialPointCloudMap_Request;
using Response = autoware_map_msgs::srv::GetDifferentialPointCloudMap_Response;

Request request_with_radius(float radius) {
  Request q;
  q.area().center_x(1.5f);
  q.area().radius(radius);
  q.cached_ids({"a.pcd", "b.pcd"});
  return q;
}

// A server that tells which request it answers: the radius asked for, in the header's frame id.
void echo_radius(const Request& q, Response& r) {
  r.header().frame_id(std::to_string(static_cast<int>(q.area().radius())));
  r.ids_to_remove(q.cached_ids());
}

TEST(Services, TopicNamesAreRmwFastrtps) {
  const auto t = transport::dds_service_topics("/map/get_differential_pointcloud_map");
  EXPECT_EQ(t.request, "rq/map/get_differential_pointcloud_mapRequest");
  EXPECT_EQ(t.reply, "rr/map/get_differential_pointcloud_mapReply");
  EXPECT_EQ(transport::dds_service_topics("relative").request, "rq/relativeRequest");
  EXPECT_THROW(transport::dds_service_topics("/bad//name"), std::invalid_argument);

  auto o = loopback("remapped");
  o.remaps = {{"pcd_loader_service", "/map/get_differential_pointcloud_map"}};
  Participant p(o);
  EXPECT_EQ(p.resolve("pcd_loader_service"), "/map/get_differential_pointcloud_map");
  EXPECT_EQ(p.resolve("other"), "/other");
}

TEST(Services, ClientsGetTheAnswersToTheirOwnRequests) {
  Participant server_side(loopback("server")), client_side(loopback("client"));
  transport::ServiceServer<Request, Response> server(server_side, "/map/get_differential_pointcloud_map", echo_radius);
  transport::ServiceClient<Request, Response> a(client_side, "/map/get_differential_pointcloud_map");
  transport::ServiceClient<Request, Response> b(client_side, "/map/get_differential_pointcloud_map");
  ASSERT_TRUE(a.wait_for_service(10s));
  ASSERT_TRUE(b.wait_for_service(10s));

  // Both clients' readers hear every reply: each must take only its own, by reader and sequence.
  std::vector<std::thread> callers;
  std::atomic<int> right{0};
  for (int i = 0; i < 6; ++i)
    callers.emplace_back([&, i] {
      auto& c = i % 2 ? a : b;
      const auto r = c.call(request_with_radius(static_cast<float>(10 + i)), 10s);
      if (r && r->header().frame_id() == std::to_string(10 + i) && r->ids_to_remove().size() == 2) ++right;
    });
  for (auto& t : callers) t.join();
  EXPECT_EQ(right.load(), 6);
  // The server counts a reply once written, which may be after the client has taken it.
  for (int i = 0; i < 200 && server.served() < 6; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(server.served(), 6u);

  // What the ROS 2 graph sees: the service's two topics, typed as rmw_fastrtps types them.
  const auto topics = client_side.topics();
  const auto has = [&](const std::string& name, const std::string& type) {
    return std::any_of(topics.begin(), topics.end(), [&](const auto& t) { return t.topic == name && t.type == type; });
  };
  EXPECT_TRUE(has("rq/map/get_differential_pointcloud_mapRequest",
                  "autoware_map_msgs::srv::dds_::GetDifferentialPointCloudMap_Request_"));
  EXPECT_TRUE(has("rr/map/get_differential_pointcloud_mapReply",
                  "autoware_map_msgs::srv::dds_::GetDifferentialPointCloudMap_Response_"));
}

TEST(Services, NoServerMeansNoAnswerWithinTheTimeout) {
  Participant p(loopback("alone"));
  transport::ServiceClient<Request, Response> c(p, "/nobody_serves_this");
  EXPECT_FALSE(c.wait_for_service(200ms));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(c.call(request_with_radius(1), 300ms).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
}

// What arrives on a bare DDS reader, with its identities.
template <class M>
struct Taken {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::pair<M, ReceiveInfo>> samples;
  auto callback() {
    return [this](const M& m, const ReceiveInfo& info) {
      std::lock_guard lock(mutex);
      samples.emplace_back(m, info);
      cv.notify_all();
    };
  }
  bool wait(std::size_t n) {
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, 10s, [&] { return samples.size() >= n; });
  }
};

TEST(Services, OurClientSpeaksToAnRmwFastrtpsServer) {
  const auto names = transport::dds_service_topics("/map/get_differential_pointcloud_map");
  Participant peer(loopback("rclcpp_server")), ours(loopback("client"));
  Taken<Request> requests;
  auto request_reader = peer.reader<Request>("dds:" + names.request, Qos::services(), requests.callback());
  auto reply_writer = peer.writer<Response>("dds:" + names.reply, Qos::services());
  transport::ServiceClient<Request, Response> client(ours, "/map/get_differential_pointcloud_map");
  ASSERT_TRUE(client.wait_for_service(10s));

  std::optional<Response> answer;
  std::thread call([&] { answer = client.call(request_with_radius(7), 10s); });
  ASSERT_TRUE(requests.wait(1));
  const ReceiveInfo info = requests.samples[0].second;
  // The request names a reply reader of the client's participant (same GUID prefix, another entity).
  ASSERT_TRUE(info.related.known());
  EXPECT_TRUE(std::equal(info.related.writer_guid.begin(), info.related.writer_guid.begin() + 12,
                         info.sample.writer_guid.begin()));
  EXPECT_NE(info.related.writer_guid, info.sample.writer_guid);
  EXPECT_GT(info.sample.sequence, 0);

  // A reply to somebody else's request first (another sequence number): not taken.
  Response other;
  other.header().frame_id("not yours");
  ASSERT_TRUE(reply_writer.write(other, SampleId{info.related.writer_guid, info.sample.sequence + 100}));
  // rmw_fastrtps' server: the request's identity with the reply reader's GUID put in.
  Response r;
  r.header().frame_id("yours");
  ASSERT_TRUE(reply_writer.write(r, SampleId{info.related.writer_guid, info.sample.sequence}));
  call.join();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->header().frame_id(), "yours");
}

TEST(Services, OurServerAnswersAnRmwFastrtpsClient) {
  const auto names = transport::dds_service_topics("/map/get_differential_pointcloud_map");
  Participant ours(loopback("server")), peer(loopback("rclcpp_client"));
  transport::ServiceServer<Request, Response> server(ours, "/map/get_differential_pointcloud_map", echo_radius);
  Taken<Response> replies;
  auto reply_reader = peer.reader<Response>("dds:" + names.reply, Qos::services(), replies.callback());
  auto request_writer = peer.writer<Request>("dds:" + names.request, Qos::services());
  ASSERT_TRUE(request_writer.wait_for_readers(1, 10s));
  ASSERT_TRUE(reply_reader.wait_for_writers(1, 10s));

  // rclcpp on Fast DDS: the request's related identity names its reply reader.
  const auto sent = request_writer.write(request_with_radius(42), SampleId{reply_reader.guid(), 0});
  ASSERT_TRUE(sent.has_value());
  ASSERT_TRUE(replies.wait(1));
  const auto& [reply, info] = replies.samples[0];
  EXPECT_EQ(reply.header().frame_id(), "42");
  EXPECT_EQ(info.related.writer_guid, reply_reader.guid());
  EXPECT_EQ(info.related.sequence, sent->sequence);

  // An older client that names nothing: answered with its request writer's identity.
  const auto plain = request_writer.write(request_with_radius(43), SampleId{});
  ASSERT_TRUE(plain.has_value());
  ASSERT_TRUE(replies.wait(2));
  EXPECT_EQ(replies.samples[1].first.header().frame_id(), "43");
  EXPECT_EQ(replies.samples[1].second.related, *plain);
}

}  // namespace
}  // namespace ndtloc
