// The QoS profiles ROS 2 uses (rmw/qos_profiles.h, tf2_ros/qos.hpp), as plain values.
#pragma once

#include <cstdint>

namespace ndtloc::transport {

enum class Reliability : std::uint8_t { BestEffort, Reliable };
enum class Durability : std::uint8_t { Volatile, TransientLocal };

struct Qos {
  Reliability reliability = Reliability::Reliable;
  Durability durability = Durability::Volatile;
  std::int32_t depth = 10;  // KEEP_LAST

  static Qos sensor_data() { return {Reliability::BestEffort, Durability::Volatile, 5}; }
  static Qos system_default() { return {Reliability::Reliable, Durability::Volatile, 10}; }
  // rmw_qos_profile_services_default: what ROS 2 clients and servers use on rq/ and rr/ topics.
  static Qos services() { return {Reliability::Reliable, Durability::Volatile, 10}; }
  // A latched topic (/map): late subscribers get the last message.
  static Qos latched() { return {Reliability::Reliable, Durability::TransientLocal, 1}; }
  static Qos tf() { return {Reliability::Reliable, Durability::Volatile, 100}; }
  // A fast reliable stream every sample of which counts (odometry at 50-100 Hz integrated between
  // scans): history for a few seconds of samples, so a busy moment of the receiving side loses none.
  static Qos odometry() { return {Reliability::Reliable, Durability::Volatile, 500}; }
  // A replay's stream that must lose nothing to a receiver that falls behind for a while (reliable,
  // 200 samples of history: KEEP_LAST overwrites what a slow reader has not acknowledged).
  static Qos lossless() { return {Reliability::Reliable, Durability::Volatile, 200}; }
  // /tf_static: one message holding every static frame, kept for late subscribers.
  static Qos tf_static() { return {Reliability::Reliable, Durability::TransientLocal, 1}; }
  friend bool operator==(const Qos&, const Qos&) = default;
};

}  // namespace ndtloc::transport
