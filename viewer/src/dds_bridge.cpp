#include "ndtloc/viewer/dds_bridge.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/thread_priority.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/message_dispatch.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace ndtloc::viewer {

std::vector<BridgeTopic> viewer_topics() {
  return {
      {"/map", "sensor_msgs/msg/PointCloud2", true, true},
      {"/scan_matched_pointcloud", "sensor_msgs/msg/PointCloud2", true, false},
      {"/localized_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", false, false},
      {"/reference_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", false, false},
      {"/ndt_status", "diagnostic_msgs/msg/DiagnosticArray", false, false},
      {"/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", false, false},
      {"/tf", "tf2_msgs/msg/TFMessage", false, false},
  };
}

namespace {

constexpr std::size_t kMaxOrdered = 1000;  // per topic, waiting for the bridge's thread
constexpr const char* kScoresTopic = "/ndtloc/scan_scores";

using Payload = std::shared_ptr<const std::vector<std::byte>>;

std::uint64_t now_ns() { return static_cast<std::uint64_t>(transport::now_ns()); }

}  // namespace

struct DdsBridge::Impl {
  ViewerServer* server = nullptr;
  BridgeOptions options;
  mutable std::mutex mutex;  // every feed's pending messages, and the statistics
  std::condition_variable wake;
  bool stop = false;
  BridgeStatistics stats;
  std::uint32_t scores_channel = 0;
  NdtMap score_map;          // the bridge's thread's: built from each /map

  // One topic: its reader keeps copies for the bridge's thread (a copy assigned into a kept
  // message reuses its buffers).
  struct Feed {
    virtual ~Feed() = default;
    virtual bool forward(Impl& bridge) = 0;  // one pending message to the viewer; false when none
    virtual bool deliver(Impl& bridge, std::span<const std::byte> cdr) = 0;  // as if the reader took it
    virtual const BridgeTopic& shown() const = 0;
  };
  template <class T>
  struct TypedFeed : Feed {
    BridgeTopic topic;
    std::uint32_t channel = 0;
    transport::Reader<T> reader;
    // Guarded by Impl::mutex. Droppable topics keep the latest in `latest`, the others a ring of
    // messages in order; a message is assigned into a kept one and swapped out with `taken`, so
    // their buffers are reused and, once the ring has grown to the most ever waiting, nothing is
    // allocated on the thread that delivers (in-process, the publisher's).
    std::vector<std::pair<T, std::uint64_t>> ring;  // message, receive time
    std::size_t head = 0, waiting = 0;
    T latest;
    std::uint64_t latest_stamp = 0;
    bool has_latest = false;
    T taken;
    T delivered;  // deliver()'s decoded message

    const BridgeTopic& shown() const override { return topic; }
    bool deliver(Impl& b, std::span<const std::byte> cdr) override {
      if (!transport::from_cdr(cdr, delivered)) {
        b.undecodable(topic, "its CDR does not decode as " + topic.ros2_type);
        return false;
      }
      b.keep(*this, delivered);
      return true;
    }

    bool forward(Impl& b) override {
      std::uint64_t stamp = 0;
      {
        std::lock_guard lock(b.mutex);
        if (topic.droppable) {
          if (!has_latest) return false;
          std::swap(taken, latest);
          stamp = latest_stamp, has_latest = false;
        } else {
          if (waiting == 0) return false;
          std::swap(taken, ring[head].first);
          stamp = ring[head].second;
          head = (head + 1) % ring.size(), --waiting;
        }
      }
      b.send(*this, taken, stamp);
      return true;
    }
  };
  std::vector<std::unique_ptr<Feed>> feeds;
  std::thread thread;

  template <class T>
  void keep(TypedFeed<T>& f, const T& m) {
    {
      std::lock_guard lock(mutex);
      if (f.topic.droppable) {
        f.latest = m, f.latest_stamp = now_ns();
        if (f.has_latest) ++stats.dropped;
        f.has_latest = true;
      } else if (f.waiting < kMaxOrdered) {
        if (f.waiting == f.ring.size()) {  // full: one more slot, at the end of the order
          std::rotate(f.ring.begin(), f.ring.begin() + static_cast<std::ptrdiff_t>(f.head), f.ring.end());
          f.head = 0;
          f.ring.emplace_back();
        }
        auto& slot = f.ring[(f.head + f.waiting) % f.ring.size()];
        slot.first = m, slot.second = now_ns();
        ++f.waiting;
      } else {
        ++stats.dropped;
        return;
      }
    }
    wake.notify_one();
  }

  void publish(std::uint32_t channel, std::vector<std::byte> cdr, std::uint64_t stamp) {
    server->publish(channel, std::make_shared<const std::vector<std::byte>>(std::move(cdr)), stamp);
    std::lock_guard lock(mutex);
    ++stats.forwarded;
  }
  void undecodable(const BridgeTopic& t, const std::string& why) {
    std::fprintf(stderr, "viewer: a %s message not shown: %s\n", t.topic.c_str(), why.c_str());
    std::lock_guard lock(mutex);
    ++stats.undecodable;
  }

  template <class T>
  void send(const TypedFeed<T>& f, const T& m, std::uint64_t stamp) {
    std::vector<std::byte> cdr;
    if constexpr (std::is_same_v<T, sensor_msgs::msg::PointCloud2>) {
      if (f.topic.latched) return send_map(f, m, stamp);
      if (options.score_resolution > 0 && !score_map.empty()) send_scores(f, m, stamp);
    }
    if constexpr (std::is_same_v<T, geometry_msgs::msg::PoseWithCovarianceStamped>)
      if (f.topic.topic == "/localized_pose") server->publish_time(static_cast<std::uint64_t>(transport::to_nanoseconds(m.header().stamp())));
    transport::to_cdr(m, cdr);
    publish(f.channel, std::move(cdr), stamp);
  }

  // /map thinned for the page (sent once a map), and the NDT map its scans are scored in.
  void send_map(const TypedFeed<sensor_msgs::msg::PointCloud2>& f, const sensor_msgs::msg::PointCloud2& m, std::uint64_t stamp) {
    std::string error;
    const auto cloud = transport::to_point_cloud(m, error);
    if (!cloud) return undecodable(f.topic, error);
    std::vector<Eigen::Vector3f> points = finite_points(*cloud);
    if (options.score_resolution > 0) {
      NdtMapOptions o;
      o.resolution = options.score_resolution;
      o.min_points = options.score_min_points;
      o.kdtree = false;
      score_map = NdtMap::build(points, o);
    }
    if (options.map_leaf > 0) {
      VoxelGridOptions v;
      v.leaf = Eigen::Vector3d::Constant(options.map_leaf);
      points = voxel_grid(points, v);
    }
    std::vector<std::byte> cdr;
    transport::to_cdr(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(points), m.header()), cdr);
    publish(f.channel, std::move(cdr), stamp);
  }

  // The matched scan (map frame) with each point's score: x, y, z, score.
  void send_scores(const TypedFeed<sensor_msgs::msg::PointCloud2>& f, const sensor_msgs::msg::PointCloud2& m, std::uint64_t stamp) {
    std::string error;
    const auto cloud = transport::to_point_cloud(m, error);
    if (!cloud) return undecodable(f.topic, error);
    const std::vector<Eigen::Vector3f> points = finite_points(*cloud);
    PointCloud out({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1},
                    {"score", ScalarType::Float32, 1}},
                   points.size());
    auto x = out.column<float>("x"), y = out.column<float>("y"), z = out.column<float>("z"), s = out.column<float>("score");
    for (std::size_t i = 0; i < points.size(); ++i) x[i] = points[i].x(), y[i] = points[i].y(), z[i] = points[i].z();
    point_scores(score_map, points, NeighbourSearch::Direct7, ndt_constants(score_map.resolution(), 0.55), s);
    std::vector<std::byte> cdr;
    transport::to_cdr(transport::to_point_cloud2(out, m.header()), cdr);
    publish(scores_channel, std::move(cdr), stamp);
  }

  void run() {
    for (;;) {
      {
        std::unique_lock lock(mutex);
        wake.wait_for(lock, std::chrono::milliseconds(200));
        if (stop) return;
      }
      for (bool any = true; any;) {
        any = false;
        for (auto& f : feeds) any |= f->forward(*this);
      }
    }
  }
};

DdsBridge::DdsBridge(transport::Participant& participant, ViewerServer& server, std::vector<BridgeTopic> topics,
                     BridgeOptions options)
    : DdsBridge(&participant, server, std::move(topics), options) {}

DdsBridge::DdsBridge(ViewerServer& server, std::vector<BridgeTopic> topics, BridgeOptions options)
    : DdsBridge(nullptr, server, std::move(topics), options) {}

DdsBridge::DdsBridge(transport::Participant* participant, ViewerServer& server, std::vector<BridgeTopic> topics,
                     BridgeOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& b = *impl_;
  b.server = &server;
  b.options = options;
  b.scores_channel = server.advertise(kScoresTopic, "sensor_msgs/msg/PointCloud2",
                                      io::msg::ros2msg_definition("sensor_msgs/msg/PointCloud2"), true, false);
  for (const BridgeTopic& t : topics) {
    const auto dds_type = transport::dds_type_name(t.ros2_type);
    const bool known = dds_type && transport::with_message_type(*dds_type, [&](auto type) {
      using T = typename decltype(type)::type;
      auto feed = std::make_unique<Impl::TypedFeed<T>>();
      feed->topic = t;
      feed->channel = server.advertise(t.topic, t.ros2_type, io::msg::ros2msg_definition(t.ros2_type), t.droppable, t.latched);
      // Best effort matches any writer; a latched topic needs TRANSIENT_LOCAL for what came before.
      const transport::Qos qos = t.latched ? transport::Qos::latched()
                                           : transport::Qos{transport::Reliability::BestEffort, transport::Durability::Volatile, 100};
      auto* f = feed.get();
      if (participant)
        feed->reader = participant->reader<T>(t.topic, qos, [&b, f](const T& m, const transport::ReceiveInfo&) { b.keep(*f, m); });
      b.feeds.push_back(std::move(feed));
    });
    if (!known) throw std::invalid_argument("viewer: topic " + t.topic + " has a type transport does not speak: " + t.ros2_type);
  }
  b.thread = std::thread([&b] {
    lower_this_thread_priority();  // encoding, thinning and scoring for the viewer: below the matcher
    b.run();
  });
}

DdsBridge::~DdsBridge() {
  Impl& b = *impl_;
  {
    std::lock_guard lock(b.mutex);
    b.stop = true;
  }
  b.wake.notify_all();
  b.thread.join();
  b.feeds.clear();  // the readers go before the state their callbacks keep messages in
}

bool DdsBridge::deliver(const std::string& topic, std::span<const std::byte> cdr) {
  for (auto& f : impl_->feeds)
    if (f->shown().topic == topic) return f->deliver(*impl_, cdr);
  return false;
}

bool DdsBridge::shows(const std::string& topic, const std::string& ros2_type) const {
  for (const auto& f : impl_->feeds)
    if (f->shown().topic == topic && f->shown().ros2_type == ros2_type) return true;
  return false;
}

BridgeStatistics DdsBridge::statistics() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace ndtloc::viewer
