// `ndtloc topic list|echo|hz|pub-pcd` and `ndtloc static-tf`: the ros2 topic tools for users without
// ROS 2, over the same transport as the daemon.
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/runtime/static_transform.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "dds_tools.hpp"
#include "message_json.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/static_transforms.hpp"

namespace ndtloc::tools {
namespace {

using Clock = std::chrono::steady_clock;

// Sleeps until a signal or `seconds` (0: no limit) have passed.
void run_until_stopped(double seconds) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (!runtime::stop_requested() && (seconds <= 0 || Clock::now() < until)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

// ---- list ----------------------------------------------------------------------------------------

struct ListArgs {
  DomainArgs domain;
  double wait = 2.0;
  bool json = false;
  bool all = false;
};

void run_list(const ListArgs& a) {
  transport::Participant p(participant_options(a.domain, "ndtloc_topic_list"));
  run_until_stopped(a.wait);
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& t : p.topics()) {
    const auto ros = transport::ros_topic_name(t.topic);
    if (!ros && !a.all) continue;
    if (a.json)
      out.push_back({{"topic", ros ? *ros : t.topic}, {"type", ros_type_or_raw(t.type)}, {"publishers", t.writers},
                     {"subscribers", t.readers}, {"type_hash", t.type_hash}});  // "" from Humble's nodes
    else
      std::printf("%s [%s]\n", (ros ? *ros : t.topic).c_str(), ros_type_or_raw(t.type).c_str());
  }
  if (a.json) std::printf("%s\n", out.dump().c_str());
}

// ---- echo ----------------------------------------------------------------------------------------

struct EchoArgs {
  DomainArgs domain;
  std::string topic, type;
  int count = 0;  // 0: until stopped
  double timeout = 0, wait = 5.0;
  bool json = false, latched = false;
  std::size_t max_array = 64;
};

// Messages formatted on the middleware thread, printed on the main one.
struct Lines {
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::string> lines;
  void push(std::string s) {
    std::lock_guard lock(mutex);
    lines.push_back(std::move(s));
    cv.notify_all();
  }
};

int run_echo(const EchoArgs& a) {
  runtime::install_stop_handlers();
  transport::Participant p(participant_options(a.domain, "ndtloc_topic_echo"));
  const std::string type = topic_type(p, a.topic, a.type, a.wait);
  // Best effort matches every writer; --latched asks transient-local writers for their history.
  const transport::Qos qos = a.latched ? transport::Qos::latched() : transport::Qos{transport::Reliability::BestEffort,
                                                                                      transport::Durability::Volatile, 10};
  Lines lines;
  const JsonOptions options{a.max_array};
  std::shared_ptr<void> reader;
  const bool known = transport::with_message_type(type, [&]<class T>(std::type_identity<T>) {
    auto r = p.reader<T>(a.topic, qos, [&](const T& m, const transport::ReceiveInfo&) {
      const auto tree = to_json(m, options);
      lines.push(a.json ? tree.dump() + "\n" : to_yaml(tree));
    });
    reader = std::make_shared<transport::Reader<T>>(std::move(r));
  });
  if (!known) throw std::runtime_error(a.topic + " carries " + ros_type_or_raw(type) + ", which ndtloc cannot decode");
  int printed = 0;
  const auto until = Clock::now() + std::chrono::duration<double>(a.timeout);
  while (!runtime::stop_requested() && (a.count == 0 || printed < a.count)) {
    std::unique_lock lock(lines.mutex);
    lines.cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return !lines.lines.empty(); });
    while (!lines.lines.empty() && (a.count == 0 || printed < a.count)) {
      std::fputs(lines.lines.front().c_str(), stdout);
      std::fflush(stdout);
      lines.lines.pop_front();
      ++printed;
    }
    if (a.timeout > 0 && printed == 0 && Clock::now() > until) {
      std::fprintf(stderr, "ndtloc: no message on %s within %g s\n", a.topic.c_str(), a.timeout);
      return 1;
    }
  }
  return 0;
}

// ---- hz ------------------------------------------------------------------------------------------

struct HzArgs {
  DomainArgs domain;
  std::string topic, type;
  double duration = 0, wait = 5.0;
  bool json = false;
};

// Running figures of the arrivals (nothing kept per message: hz may run for days). For stamped
// messages also the longest period between two arrivals whose stamps do not go back: a recording
// played in a loop starts its stamps again at each seam, and the gap there is the loop's, not a stall.
struct Arrivals {
  std::mutex mutex;
  std::size_t messages = 0;
  double first = 0, last = 0;  // seconds since start
  double min = 1e300, max = 0, sum = 0, sum2 = 0;  // of the periods
  double max_in_order = 0;     // of the periods whose stamps did not go back
  std::size_t stamps_back = 0;
  std::optional<std::int64_t> last_stamp;
  std::size_t bytes = 0;       // after the first message
  void add(double t, std::size_t n, std::optional<std::int64_t> stamp) {
    std::lock_guard lock(mutex);
    const std::optional<std::int64_t> before = last_stamp;
    last_stamp = stamp;
    if (messages++ == 0) {
      first = last = t;
      return;
    }
    const double d = t - last;
    min = std::min(min, d), max = std::max(max, d), sum += d, sum2 += d * d;
    if (stamp && before && *stamp < *before) ++stamps_back;
    else max_in_order = std::max(max_in_order, d);
    last = t;
    bytes += n;
  }
};

int run_hz(const HzArgs& a) {
  runtime::install_stop_handlers();
  transport::Participant p(participant_options(a.domain, "ndtloc_topic_hz"));
  const std::string type = topic_type(p, a.topic, a.type, a.wait);
  const auto start = Clock::now();
  Arrivals arrivals;
  std::shared_ptr<void> reader;
  const transport::Qos qos{transport::Reliability::BestEffort, transport::Durability::Volatile, 100};
  const bool known = transport::with_message_type(type, [&]<class T>(std::type_identity<T>) {
    auto r = p.reader<T>(a.topic, qos, [&](const T& m, const transport::ReceiveInfo&) {
      std::optional<std::int64_t> stamp;
      if constexpr (requires { m.header().stamp(); }) stamp = transport::to_nanoseconds(m.header().stamp());
      arrivals.add(std::chrono::duration<double>(Clock::now() - start).count(), transport::serialized_size(m), stamp);
    });
    reader = std::make_shared<transport::Reader<T>>(std::move(r));
  });
  if (!known) throw std::runtime_error(a.topic + " carries " + ros_type_or_raw(type) + ", which ndtloc cannot decode");
  struct Stats {
    std::size_t messages = 0, stamps_back = 0;
    double rate = 0, min = 0, max = 0, max_in_order = 0, stddev = 0, bandwidth = 0;
  };
  auto stats = [&] {
    std::lock_guard lock(arrivals.mutex);
    Stats s;
    s.messages = arrivals.messages;
    if (s.messages < 2) return s;
    const double span = arrivals.last - arrivals.first, n = static_cast<double>(s.messages - 1), mean = arrivals.sum / n;
    s.rate = n / span;
    s.min = arrivals.min, s.max = arrivals.max, s.max_in_order = arrivals.max_in_order;
    s.stamps_back = arrivals.stamps_back;
    s.stddev = std::sqrt(std::max(0.0, arrivals.sum2 / n - mean * mean));
    s.bandwidth = static_cast<double>(arrivals.bytes) / span;
    return s;
  };
  auto next_report = Clock::now() + std::chrono::seconds(1);
  const auto until = start + std::chrono::duration<double>(a.duration);
  while (!runtime::stop_requested() && (a.duration <= 0 || Clock::now() < until)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!a.json && Clock::now() >= next_report) {
      next_report += std::chrono::seconds(1);
      const Stats s = stats();
      if (s.messages < 2) {
        std::printf("no new messages\n");
      } else {
        std::printf("average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %zu\n", s.rate, s.min, s.max,
                    s.stddev, s.messages);
        std::printf("bandwidth: %.2f KB/s\n", s.bandwidth / 1000.0);
      }
      std::fflush(stdout);
    }
  }
  if (a.json) {
    const Stats s = stats();
    std::printf("%s\n", nlohmann::ordered_json{{"topic", a.topic},
                                       {"type", ros_type_or_raw(type)},
                                       {"messages", s.messages},
                                       {"rate_hz", s.rate},
                                       {"min_period_s", s.min},
                                       {"max_period_s", s.max},
                                       {"max_period_in_order_s", s.max_in_order},
                                       {"stamps_went_back", s.stamps_back},
                                       {"stddev_period_s", s.stddev},
                                       {"bandwidth_bytes_per_s", s.bandwidth}}
                            .dump()
                            .c_str());
  }
  return 0;
}

// ---- pub-pcd -------------------------------------------------------------------------------------

struct PubPcdArgs {
  DomainArgs domain;
  std::string topic, file, frame = "map";
  bool latched = false, best_effort = false;
  double rate = 0, duration = 0;
};

int run_pub_pcd(const PubPcdArgs& a) {
  runtime::install_stop_handlers();
  const PointCloud cloud = io::read_pcd(a.file);
  auto message = transport::to_point_cloud2(cloud, transport::header_now(a.frame));
  transport::Participant p(participant_options(a.domain, "ndtloc_pub_pcd"));
  auto writer = p.writer<sensor_msgs::msg::PointCloud2>(
      a.topic, a.latched       ? transport::Qos::latched()
               : a.best_effort ? transport::Qos::sensor_data()
                               : transport::Qos::system_default());
  if (!writer.write(message)) throw std::runtime_error("could not publish on " + a.topic);
  std::fprintf(stderr, "ndtloc: published %zu points (%zu bytes) on %s%s\n", cloud.size(), message.data().size(),
               a.topic.c_str(), a.latched ? ", latched" : "");
  const auto start = Clock::now();
  while (!runtime::stop_requested() && (a.duration <= 0 || Clock::now() - start < std::chrono::duration<double>(a.duration))) {
    if (a.rate > 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / a.rate));
      message.header().stamp(transport::to_time(transport::now_ns()));
      writer.write(message);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  return 0;
}

// ---- static-tf -----------------------------------------------------------------------------------

struct StaticTfArgs {
  DomainArgs domain;
  std::vector<std::string> args;  // x y z qx qy qz qw parent child, or x y z roll pitch yaw parent child
  double duration = 0;
};

int run_static_tf(const StaticTfArgs& a) {
  runtime::install_stop_handlers();
  std::string text;
  for (const std::string& w : a.args) text += (text.empty() ? "" : " ") + w;
  const runtime::StaticTransform t = runtime::parse_static_transform(text);
  transport::Participant p(participant_options(a.domain, "ndtloc_static_tf"));
  transport::StaticTransformBroadcaster broadcaster(p);
  broadcaster.send(transport::to_transform_stamped(t.parent_from_child, transport::now_ns(), t.parent, t.child));
  std::fprintf(stderr, "ndtloc: publishing %s -> %s on /tf_static\n", t.parent.c_str(), t.child.c_str());
  run_until_stopped(a.duration);
  return 0;
}

}  // namespace

void add_topic_commands(CLI::App& app) {
  CLI::App* topic = app.add_subcommand("topic", "Inspect and publish ROS 2 topics over DDS (no ROS 2 needed)");
  topic->require_subcommand(1);

  auto list = std::make_shared<ListArgs>();
  CLI::App* l = topic->add_subcommand("list", "Topics and their types seen on the domain");
  add_domain_options(l, list->domain);
  l->add_option("--wait", list->wait, "Seconds of discovery before listing");
  l->add_flag("--json", list->json, "One JSON array of {topic, type, publishers, subscribers}");
  l->add_flag("--all", list->all, "Also DDS topics that are not ROS topics");
  l->callback([list] { run_list(*list); });

  auto echo = std::make_shared<EchoArgs>();
  CLI::App* e = topic->add_subcommand("echo", "Print the messages of a topic");
  e->add_option("topic", echo->topic, "ROS topic name")->required();
  add_domain_options(e, echo->domain);
  e->add_option("--type", echo->type, "Message type (pkg/msg/Name); default: the publisher's");
  e->add_option("--count", echo->count, "Exit after this many messages");
  e->add_option("--timeout", echo->timeout, "Fail if no message came within this many seconds");
  e->add_option("--wait", echo->wait, "Seconds to wait for a publisher when no --type is given");
  e->add_option("--max-array", echo->max_array, "Longer arrays print as their type and length");
  e->add_flag("--json", echo->json, "One JSON object per message and line");
  e->add_flag("--latched", echo->latched, "Reliable, transient local: get what latched publishers hold");
  e->callback([echo] {
    if (const int rc = run_echo(*echo)) std::exit(rc);
  });

  auto hz = std::make_shared<HzArgs>();
  CLI::App* h = topic->add_subcommand("hz", "Message rate and bandwidth of a topic");
  h->add_option("topic", hz->topic, "ROS topic name")->required();
  add_domain_options(h, hz->domain);
  h->add_option("--type", hz->type, "Message type (pkg/msg/Name); default: the publisher's");
  h->add_option("--duration", hz->duration, "Stop after this many seconds (default: on Ctrl-C)");
  h->add_option("--wait", hz->wait, "Seconds to wait for a publisher when no --type is given");
  h->add_flag("--json", hz->json, "One JSON object at the end instead of a report every second");
  h->callback([hz] { run_hz(*hz); });

  auto pub = std::make_shared<PubPcdArgs>();
  CLI::App* pp = topic->add_subcommand("pub-pcd", "Publish a PCD file as sensor_msgs/PointCloud2");
  pp->add_option("topic", pub->topic, "ROS topic name")->required();
  pp->add_option("file", pub->file, "PCD file")->required()->check(CLI::ExistingFile);
  add_domain_options(pp, pub->domain);
  pp->add_option("--frame", pub->frame, "header.frame_id");
  pp->add_flag("--latched", pub->latched, "Reliable, transient local, depth 1 (as a map server)");
  pp->add_flag("--best-effort", pub->best_effort, "The sensor-data QoS (best effort, depth 5), as LiDAR drivers publish")
      ->excludes("--latched");
  pp->add_option("--rate", pub->rate, "Publish again at this rate (Hz); default: once");
  pp->add_option("--duration", pub->duration, "Exit after this many seconds (default: on Ctrl-C)");
  pp->callback([pub] { run_pub_pcd(*pub); });

  auto tf = std::make_shared<StaticTfArgs>();
  CLI::App* st = app.add_subcommand("static-tf", "Publish a static transform on /tf_static, as tf2_ros' "
                                                 "static_transform_publisher");
  st->add_option("x y z qx qy qz qw parent child", tf->args,
                 "Translation (m), rotation (a quaternion, or roll pitch yaw in radians), frames")
      ->expected(8, 9)
      ->required();
  add_domain_options(st, tf->domain);
  st->add_option("--duration", tf->duration, "Exit after this many seconds (default: on Ctrl-C)");
  st->callback([tf] { run_static_tf(*tf); });
}

}  // namespace ndtloc::tools
