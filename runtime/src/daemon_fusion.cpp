#include "daemon_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "streamed_trajectory.hpp"
#include "ndtloc/runtime/fusion_node.hpp"
#include "ndtloc/runtime/fusion_publisher.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {
namespace {

constexpr const char* kNdtTopic = "/localized_pose";

// An input fed by one of the daemon's recorded streams.
struct Subscriber {
  std::size_t filter;
  int input;
};

template <class Message> struct CsvStream {
  std::vector<Message> messages;
  std::size_t next = 0;
  std::vector<Subscriber> to;
  double peek() const {
    return next < messages.size() ? from_ns(messages[next].header.stamp_ns) : std::numeric_limits<double>::infinity();
  }
};

// A recording's fusion topics (and /tf, /tf_static), read one message ahead as the clock passes them.
struct BagStream {
  std::string path;
  std::unique_ptr<io::BagReader> reader;
  std::map<std::uint32_t, std::vector<Subscriber>> to;  // by topic index
  std::vector<std::uint32_t> tf_topics;
  io::BagMessage message;
  bool pending = false;
  std::uint64_t malformed = 0;
  double peek() const { return pending ? from_ns(message.log_time_ns) : std::numeric_limits<double>::infinity(); }
};

std::string feed_names(const RunConfig& c, const std::string& odometry, const std::string& imu) {
  std::string s = std::string(kNdtTopic) + " (the NDT pose)";
  if (!odometry.empty()) s += ", " + odometry + " (odometry)";
  if (!imu.empty()) s += ", " + imu + " (imu)";
  if (!c.bag.empty() && c.replays()) s += " or a topic of " + c.bag;
  return s;
}

io::msg::PoseWithCovarianceStamped ndt_pose_message(const ScanRecord& r, const std::string& map_frame) {
  io::msg::PoseWithCovarianceStamped m;
  m.header.stamp_ns = to_ns(r.stamp);
  m.header.frame_id = map_frame;
  m.pose.position = r.pose.translation();
  m.pose.orientation = Eigen::Quaterniond(r.pose.linear());
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(m.pose.covariance.data()) = r.covariance;
  return m;
}

}  // namespace

struct DaemonFusion::Impl {
  struct Filter {
    DaemonFusionConfig c;
    std::vector<int> ndt_inputs;
    bool posed = false;  // the first good NDT pose set the estimate
    std::optional<io::TumWriter> trajectory;
    std::mutex trajectory_mutex;  // live: the node's thread writes, summary() reads
    std::uint64_t outputs = 0;
    // Replaying:
    std::optional<FusionSession> session;
    std::optional<FusionPublisher> publisher;
    // Ticks on one grid from the clock's start: filters of one frequency tick at the same instants
    // (the odom instance first), so a map instance finds the odom instance's transform of its time.
    std::int64_t tick = 0;
    double last_diagnostics = -1;
    double period() const { return 1.0 / std::max(c.config.frequency, 1e-3); }
    // Live:
    std::unique_ptr<FusionNode> node;
    // A filter of the NDT pose starts at its first one: before, it would start at the map's origin
    // from the odometry and take many scans to come over.
    bool ready() const { return ndt_inputs.empty() || posed; }
  };

  const RunConfig& config;
  bool replaying;
  TransformBuffer tf{TransformBufferOptions{.history_s = 30.0, .extrapolation_s = 0}};
  std::vector<std::unique_ptr<Filter>> filters;  // odom instances first: map instances use their odom -> base_link
  CsvStream<io::msg::Odometry> odometry;
  CsvStream<io::msg::Imu> imu;
  std::vector<BagStream> bags;
  bool clock_started = false;
  double clock_start = 0;
  double tick_time(const Filter& f) const { return clock_start + static_cast<double>(f.tick) * f.period(); }

  Impl(const RunConfig& c) : config(c), replaying(c.replays()) {}

  BagStream& bag(const std::string& path) {
    for (BagStream& b : bags)
      if (b.path == path) return b;
    BagStream& b = bags.emplace_back();
    b.path = path;
    b.reader = io::open_bag(path);
    return b;
  }
  void write(Filter& f, const FusionOutput& out) {
    std::lock_guard lock(f.trajectory_mutex);
    ++f.outputs;
    if (!f.trajectory) return;
    // The estimate's own uncertainty beside it, to hold the truth against.
    const fusion::StateMatrix& P = out.state.P;
    const double sd[] = {std::sqrt(P(fusion::kX, fusion::kX)), std::sqrt(P(fusion::kY, fusion::kY)),
                         std::sqrt(P(fusion::kZ, fusion::kZ)), std::sqrt(P(fusion::kYaw, fusion::kYaw)),
                         P(fusion::kX, fusion::kX), P(fusion::kX, fusion::kY), P(fusion::kY, fusion::kY),
                         P(fusion::kYaw, fusion::kYaw)};
    stream_pose(*f.trajectory, f.c.name, out.state.stamp, out.world_from_base(), sd);
  }
  void feed_until(double t);
  void tick(Filter& f, double t);
  void advance(double now);
};

void DaemonFusion::Impl::feed_until(double t) {
  for (; odometry.peek() <= t; ++odometry.next)
    for (const Subscriber& s : odometry.to)
      if (filters[s.filter]->ready()) filters[s.filter]->session->add(s.input, odometry.messages[odometry.next]);
  for (; imu.peek() <= t; ++imu.next)
    for (const Subscriber& s : imu.to)
      if (filters[s.filter]->ready()) filters[s.filter]->session->add(s.input, imu.messages[imu.next]);
  for (BagStream& b : bags) {
    for (; b.peek() <= t; b.pending = b.reader->next(b.message)) {
      const io::BagTopic& topic = b.reader->summary().topics[b.message.topic];
      try {
        if (std::find(b.tf_topics.begin(), b.tf_topics.end(), b.message.topic) != b.tf_topics.end()) {
          set_recorded_transforms(tf, topic, b.message.data);
          continue;
        }
        for (const Subscriber& s : b.to[b.message.topic])
          if (filters[s.filter]->ready()) add_recorded(*filters[s.filter]->session, s.input, topic, b.message.data);
      } catch (const io::msg::MessageError& e) {
        if (b.malformed++ == 0) std::fprintf(stderr, "ndtloc: fusion: %s: %s: %s\n", b.path.c_str(), topic.name.c_str(), e.what());
      }
    }
  }
}

void DaemonFusion::Impl::tick(Filter& f, double t) {
  if (const auto out = f.session->tick(t)) {
    if (f.publisher) f.publisher->publish(*out);
    write(f, *out);
    // A map instance's odom -> base_link, as the odom instance's TF would give it.
    if (!f.c.config.is_map_instance())
      tf.set(f.c.config.world_frame, f.c.config.base_link_frame, out->state.stamp, out->world_from_base(), false);
  }
  if (f.publisher && (t - f.last_diagnostics >= 1.0 || t < f.last_diagnostics)) {
    f.last_diagnostics = t;
    f.publisher->publish_diagnostics(t, *f.session);
  }
}

void DaemonFusion::Impl::advance(double now) {
  if (!clock_started) {
    // From the earliest reading, so that the motion before the first scan is in.
    clock_start = std::min({now, odometry.peek(), imu.peek()});
    for (const BagStream& b : bags) clock_start = std::min(clock_start, b.peek());
    clock_started = true;
  }
  for (;;) {
    Filter* next = nullptr;
    double next_t = 0;
    for (auto& f : filters) {  // the earliest tick; on a tie the first (an odom instance)
      const double t = tick_time(*f);
      if (f->ready() && t <= now && (!next || t < next_t)) next = f.get(), next_t = t;
    }
    if (!next) return;
    feed_until(next_t);
    tick(*next, next_t);
    ++next->tick;
  }
}

bool DaemonFusion::publishes_tf(const RunConfig& c) {
  return std::any_of(c.fusion.begin(), c.fusion.end(), [](const DaemonFusionConfig& f) { return f.config.publish_tf; });
}

DaemonFusion::DaemonFusion(const RunConfig& c, transport::Participant* participant, std::vector<StaticTransform> statics)
    : impl_(std::make_unique<Impl>(c)) {
  Impl& d = *impl_;
  for (const StaticTransform& s : statics) d.tf.set(s.parent, s.child, 0, s.parent_from_child, true);
  if (!d.replaying && !participant)
    throw std::runtime_error("fusion: a live source feeds the filters over DDS: dds.enabled must be true");
  // The daemon's sources by the topic a filter names them with.
  const std::string odometry_topic = !c.odometry_csv.empty()        ? "/odom"
                                     : !c.odometry_bag_topic.empty() ? c.odometry_bag_topic
                                                                     : c.odometry_topic;
  const std::string imu_topic = !c.imu_csv.empty() ? "/imu" : !c.imu_bag_topic.empty() ? c.imu_bag_topic : c.imu_topic;
  if (d.replaying) {
    if (!c.odometry_csv.empty()) d.odometry.messages = io::read_odometry_messages(c.odometry_csv, c.odom_frame, c.base_frame, c.csv_stddev);
    if (!c.imu_csv.empty())
      d.imu.messages = io::read_imu_messages(c.imu_csv, c.imu_frame.empty() ? c.base_frame : c.imu_frame, c.csv_stddev);
  }

  std::vector<const DaemonFusionConfig*> order;
  for (const auto& f : c.fusion) order.push_back(&f);
  std::stable_partition(order.begin(), order.end(), [](const DaemonFusionConfig* f) { return !f->config.is_map_instance(); });
  for (const DaemonFusionConfig* fc : order) {
    auto f = std::make_unique<Impl::Filter>();
    f->c = *fc;
    const std::size_t index = d.filters.size();
    for (const std::string& key : fc->config.unknown_keys)
      std::fprintf(stderr, "ndtloc: fusion %s: parameter '%s' is not robot_localization's, ignored\n", fc->name.c_str(), key.c_str());
    std::vector<std::string> in_process;
    for (std::size_t i = 0; i < fc->config.inputs.size(); ++i) {
      const FusionInput& in = fc->config.inputs[i];
      const int input = static_cast<int>(i);
      const auto fail = [&](const std::string& why) {
        throw std::runtime_error("fusion " + fc->name + ": " + in.name + " '" + in.topic + "': " + why);
      };
      if (in.topic == kNdtTopic) {
        if (in.kind != FusionInputKind::Pose) fail("the NDT pose is a pose input (poseN)");
        f->ndt_inputs.push_back(input);
        in_process.push_back(in.topic);
        continue;
      }
      const bool csv = (in.topic == odometry_topic && !c.odometry_csv.empty()) || (in.topic == imu_topic && !c.imu_csv.empty());
      if (!d.replaying && csv) fail("a CSV feeds a filter only when the source is replayed (pcap, scans, bag)");
      if (!d.replaying) continue;  // the node subscribes to it
      if (in.topic == odometry_topic && !c.odometry_csv.empty()) {
        if (in.kind != FusionInputKind::Odometry) fail("the odometry CSV reads as nav_msgs/Odometry (odomN)");
        d.odometry.to.push_back({index, input});
      } else if (in.topic == imu_topic && !c.imu_csv.empty()) {
        if (in.kind != FusionInputKind::Imu) fail("the IMU CSV reads as sensor_msgs/Imu (imuN)");
        d.imu.to.push_back({index, input});
      } else {
        const std::string path = in.topic == odometry_topic ? c.odometry_bag : in.topic == imu_topic ? c.imu_bag : c.bag;
        if (path.empty()) fail("a replay feeds its filters from recordings: not one of " + feed_names(c, odometry_topic, imu_topic));
        BagStream& b = d.bag(path);
        const int t = b.reader->summary().topic_index(in.topic);
        if (t < 0) fail("not a topic of " + path);
        b.to[static_cast<std::uint32_t>(t)].push_back({index, input});
      }
    }
    if (!fc->trajectory.empty())
      f->trajectory.emplace(fc->trajectory, trajectory_columns({"sd_x", "sd_y", "sd_z", "sd_yaw"}));
    if (d.replaying) {
      f->session.emplace(fc->config, lookup_in(d.tf));
      if (participant)
        f->publisher.emplace(*participant, fc->config, FusionTopics{fc->odometry_topic, fc->acceleration_topic, "/diagnostics"},
                             c.node_name + ": " + fc->name);
    } else {
      FusionNodeOptions o;
      o.config = fc->config;
      o.node_name = c.node_name + ": " + fc->name;
      o.odometry_topic = fc->odometry_topic;
      o.acceleration_topic = fc->acceleration_topic;
      o.in_process_topics = in_process;
      o.wait_for_set_pose = !f->ndt_inputs.empty();
      o.on_output = [&d, filter = f.get()](const FusionOutput& out) { d.write(*filter, out); };
      f->node = std::make_unique<FusionNode>(*participant, std::move(o));
    }
    d.filters.push_back(std::move(f));
  }
  // The recordings' streams: their topics and /tf, /tf_static, from the start.
  for (BagStream& b : d.bags) {
    const io::BagSummary& s = b.reader->summary();
    std::vector<std::string> wanted;
    for (const auto& [t, subscribers] : b.to) wanted.push_back(s.topics[t].name);
    for (const char* name : {"/tf", "/tf_static"})
      if (const int t = s.topic_index(name); t >= 0) b.tf_topics.push_back(static_cast<std::uint32_t>(t)), wanted.push_back(name);
    b.reader->set_topic_filter(wanted);
    b.pending = b.reader->next(b.message);
  }
}

DaemonFusion::~DaemonFusion() = default;

void DaemonFusion::on_scan(const ScanRecord& r) {
  Impl& d = *impl_;
  // The clock to the scan first: its pose is known once it is matched, after what came before it.
  if (d.replaying) d.advance(r.stamp);
  if (r.good) {
    const io::msg::PoseWithCovarianceStamped m = ndt_pose_message(r, d.config.map_frame);
    for (auto& f : d.filters)
      for (const int input : f->ndt_inputs) {
        // The first pose places the filter (robot_localization's set_pose); the rest are measurements.
        if (f->node) f->posed ? f->node->add(input, m) : f->node->set_pose(m);
        if (f->session) f->posed ? void(f->session->add(input, m)) : f->session->set_pose(m);
        if (!f->posed && d.clock_started)  // from the first tick of the grid at or after the pose
          f->tick = static_cast<std::int64_t>(std::ceil((r.stamp - d.clock_start) / f->period() - 1e-9));
        f->posed = true;
      }
  }
}

std::vector<FusionSummary> DaemonFusion::summary() const {
  std::vector<FusionSummary> out;
  for (const auto& f : impl_->filters) {
    FusionSummary s;
    s.name = f->c.name;
    s.filter = f->c.config.estimator.type == fusion::FilterType::Ukf ? "ukf" : "ekf";
    s.world_frame = f->c.config.world_frame;
    s.trajectory = f->c.trajectory;
    {
      std::lock_guard lock(f->trajectory_mutex);
      s.outputs = f->outputs;
      if (f->trajectory) s.trajectory_lost = f->trajectory->lost();
    }
    s.counts = f->node ? f->node->counts_text() : counts_text(*f->session);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace ndtloc::runtime
