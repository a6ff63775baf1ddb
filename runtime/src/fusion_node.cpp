#include "ndtloc/runtime/fusion_node.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "ndtloc/runtime/fusion_messages.hpp"
#include "ndtloc/runtime/fusion_publisher.hpp"
#include "ndtloc/core/stamp.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/transform_listener.hpp"

namespace ndtloc::runtime {

struct FusionNode::State {
  FusionNodeOptions options;
  transport::TransformListener tf;
  mutable std::mutex mutex;  // the session: middleware threads add, the filter's thread updates
  FusionSession session;
  std::optional<FusionOutput> latest;
  std::uint64_t published = 0;
  std::atomic<std::int64_t> clock_ns{0};
  std::atomic<bool> stop{false};
  std::atomic<bool> posed{false};  // wait_for_set_pose: set_pose came

  std::vector<transport::Reader<nav_msgs::msg::Odometry>> odometry;
  std::vector<transport::Reader<sensor_msgs::msg::Imu>> imu;
  std::vector<transport::Reader<geometry_msgs::msg::PoseWithCovarianceStamped>> poses;
  std::vector<transport::Reader<geometry_msgs::msg::TwistWithCovarianceStamped>> twists;
  transport::Reader<rosgraph_msgs::msg::Clock> clock;
  transport::Reader<geometry_msgs::msg::PoseWithCovarianceStamped> set_pose;
  FusionPublisher publisher;
  std::thread thread;

  State(transport::Participant& p, FusionNodeOptions o)
      : options(std::move(o)),
        tf(p, TransformBufferOptions{.history_s = 30.0, .extrapolation_s = 0}),
        session(options.config,
                [this](const std::string& target, const std::string& source, double stamp) {
                  return tf.lookup(target, source, stamp);
                }),
        publisher(p, options.config,
                  FusionTopics{options.odometry_topic, options.acceleration_topic, options.diagnostics_topic},
                  options.node_name) {}

  double now() const {
    if (options.use_sim_time) return from_ns(clock_ns.load());
    return from_ns(transport::now_ns());
  }
  void run();
};

std::string FusionNode::counts_text() const {
  std::lock_guard lock(state_->mutex);
  return runtime::counts_text(state_->session);
}

void FusionNode::State::run() {
  const double period = 1.0 / std::max(options.config.frequency, 1e-3);
  double last_stamp = -1, last_diagnostics = -1;
  const auto step = [&](double t) {
    std::optional<FusionOutput> out;
    {
      std::lock_guard lock(mutex);
      session.update(t);
      out = session.output();
      if (out) latest = out;
    }
    if (out && out->state.stamp > last_stamp) {
      last_stamp = out->state.stamp;
      publisher.publish(*out);
      if (options.on_output) options.on_output(*out);
      std::lock_guard lock(mutex);
      ++published;
    }
    if (t - last_diagnostics >= 1.0 || t < last_diagnostics) {
      last_diagnostics = t;
      std::lock_guard lock(mutex);
      publisher.publish_diagnostics(t, session);
    }
  };
  // The period is on the filter's clock, as a ROS timer's: under sim time a recording played at 40x
  // gets its 30 estimates per recorded second, not per wall second.
  const auto wall_period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options.use_sim_time ? std::min(period, 0.002) : period));
  auto next_wake = std::chrono::steady_clock::now();
  double next_tick = -1;
  while (!stop.load()) {
    next_wake += wall_period;
    std::this_thread::sleep_until(next_wake);
    if (std::chrono::steady_clock::now() > next_wake + std::chrono::seconds(1)) next_wake = std::chrono::steady_clock::now();
    const double t = now();
    if (t <= 0) continue;  // no /clock yet
    if (options.wait_for_set_pose && !posed.load()) continue;
    if (!options.use_sim_time) {
      step(t);
      continue;
    }
    if (next_tick < 0 || t < next_tick - period) next_tick = t;  // the first clock, or the clock went back
    for (int n = 0; next_tick <= t && n < 1000; ++n, next_tick += period) step(next_tick);
    if (next_tick <= t) next_tick = t;  // far behind (a clock jump): resume from now
  }
}

FusionNode::FusionNode(transport::Participant& p, FusionNodeOptions options)
    : state_(std::make_unique<State>(p, std::move(options))) {
  State& s = *state_;
  const FusionConfig& c = s.options.config;
  for (std::size_t i = 0; i < c.inputs.size(); ++i) {
    const FusionInput& in = c.inputs[i];
    const int index = static_cast<int>(i);
    if (std::find(s.options.in_process_topics.begin(), s.options.in_process_topics.end(), in.topic) !=
        s.options.in_process_topics.end())
      continue;
    const transport::Qos qos{transport::Reliability::Reliable, transport::Durability::Volatile, std::max(in.queue_size, 1)};
    const auto add = [&s, index](const auto& message) {
      if (s.options.wait_for_set_pose && !s.posed.load()) return;
      const auto m = detail::from_dds(message);
      std::lock_guard lock(s.mutex);
      s.session.add(index, m);
    };
    switch (in.kind) {
      case FusionInputKind::Odometry:
        s.odometry.push_back(p.reader<nav_msgs::msg::Odometry>(in.topic, qos, [add](const auto& m, const auto&) { add(m); }));
        break;
      case FusionInputKind::Imu:
        s.imu.push_back(p.reader<sensor_msgs::msg::Imu>(in.topic, qos, [add](const auto& m, const auto&) { add(m); }));
        break;
      case FusionInputKind::Pose:
        s.poses.push_back(p.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
            in.topic, qos, [add](const auto& m, const auto&) { add(m); }));
        break;
      case FusionInputKind::Twist:
        s.twists.push_back(p.reader<geometry_msgs::msg::TwistWithCovarianceStamped>(
            in.topic, qos, [add](const auto& m, const auto&) { add(m); }));
        break;
    }
  }
  if (s.options.use_sim_time)
    s.clock = p.reader<rosgraph_msgs::msg::Clock>(
        "/clock", {transport::Reliability::BestEffort, transport::Durability::Volatile, 1},
        [&s](const rosgraph_msgs::msg::Clock& m, const auto&) { s.clock_ns.store(transport::to_nanoseconds(m.clock())); });
  s.set_pose = p.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      s.options.set_pose_topic, transport::Qos::system_default(),
      [&s](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const auto&) {
        const auto pose = detail::from_dds(m);
        std::lock_guard lock(s.mutex);
        s.session.set_pose(pose);
        s.posed.store(true);
      });
  s.thread = std::thread([&s] { s.run(); });
}

FusionNode::~FusionNode() {
  state_->stop.store(true);
  if (state_->thread.joinable()) state_->thread.join();
}

void FusionNode::add(int input, const io::msg::PoseWithCovarianceStamped& m) {
  std::lock_guard lock(state_->mutex);
  state_->session.add(input, m);
}

void FusionNode::set_pose(const io::msg::PoseWithCovarianceStamped& m) {
  std::lock_guard lock(state_->mutex);
  state_->session.set_pose(m);
  state_->posed.store(true);
}

std::optional<FusionOutput> FusionNode::latest() const {
  std::lock_guard lock(state_->mutex);
  return state_->latest;
}

std::uint64_t FusionNode::published() const {
  std::lock_guard lock(state_->mutex);
  return state_->published;
}

}  // namespace ndtloc::runtime
