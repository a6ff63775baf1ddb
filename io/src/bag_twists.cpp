#include "ndtloc/io/bag_twists.hpp"

#include <cstdio>
#include <limits>

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/ros_messages.hpp"

namespace ndtloc::io {
namespace {

// each(message) for every message of the topic that decodes (the first that does not is named).
template <class M, class Each>
void read_messages(const std::string& path, const std::string& topic, msg::Type type, Each&& each) {
  const auto bag = open_bag(path);
  const int i = bag->summary().topic_index(topic);
  if (i < 0) throw BagError(path + ": no topic " + topic);
  const BagTopic& t = bag->summary().topics[static_cast<std::size_t>(i)];
  if (msg::type_of(t.type) != type) throw BagError(path + ": " + topic + " is " + t.type + ", not " + std::string(msg::ros2_name(type)));
  bag->set_topic_filter({topic});
  BagMessage m;
  M message;
  std::size_t bad = 0;
  while (bag->next(m)) {
    try {
      msg::decode(m.data, t.encoding, message);
    } catch (const msg::MessageError& e) {
      if (bad++ == 0) std::fprintf(stderr, "ndtloc: %s %s: skipped: %s\n", path.c_str(), topic.c_str(), e.what());
      continue;
    }
    each(message);
  }
}

template <class M, class ToTwist>
TwistBuffer read_twists(const std::string& path, const std::string& topic, msg::Type type, ToTwist&& to_twist) {
  TwistBuffer buffer(std::numeric_limits<double>::infinity());
  read_messages<M>(path, topic, type, [&](const M& m) { buffer.add(from_ns(m.header.stamp_ns), to_twist(m)); });
  return buffer;
}

}  // namespace

TwistBuffer read_odometry_bag(const std::string& path, const std::string& topic) {
  return read_twists<msg::Odometry>(path, topic, msg::Type::Odometry, [](const msg::Odometry& o) {
    Twist w;
    w.linear = o.twist.linear;
    w.angular = o.twist.angular;
    return w;
  });
}

std::vector<msg::NavSatFix> read_fixes_bag(const std::string& path, const std::string& topic) {
  std::vector<msg::NavSatFix> fixes;
  read_messages<msg::NavSatFix>(path, topic, msg::Type::NavSatFix, [&](const msg::NavSatFix& f) { fixes.push_back(f); });
  return fixes;
}

TwistBuffer read_imu_bag(const std::string& path, const std::string& topic) {
  return read_twists<msg::Imu>(path, topic, msg::Type::Imu, [](const msg::Imu& imu) {
    Twist w;
    w.angular = imu.angular_velocity;
    return w;
  });
}

}  // namespace ndtloc::io
