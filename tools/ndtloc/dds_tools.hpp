// What the DDS subcommands (topic, bag play, bag record) share: the domain options, and the message
// type behind a DDS type name.
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>

#include <CLI/CLI.hpp>

#include "ndtloc/runtime/stop_signal.hpp"
#include "ndtloc/transport/message_dispatch.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::tools {

struct DomainArgs {
  int domain = -1;  // -1: ROS_DOMAIN_ID or 0
  bool localhost = false;
  std::string transport = "default";
};

inline void add_domain_options(CLI::App* cmd, DomainArgs& a) {
  cmd->add_option("--domain", a.domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
  cmd->add_flag("--localhost", a.localhost, "Stay on 127.0.0.1 (also ROS_LOCALHOST_ONLY=1)");
  cmd->add_option("--transport", a.transport, "default | udp | shm")->check(CLI::IsMember({"default", "udp", "shm"}));
}

inline transport::ParticipantOptions participant_options(const DomainArgs& a, const std::string& node) {
  auto o = transport::ParticipantOptions::from_environment(node);
  if (a.domain >= 0) o.domain_id = a.domain;
  o.localhost_only = o.localhost_only || a.localhost;
  o.transport = a.transport == "udp" ? transport::TransportMode::Udp
                : a.transport == "shm" ? transport::TransportMode::SharedMemory
                                       : transport::TransportMode::Default;
  return o;
}

// The DDS type of a topic: given (--type pkg/msg/Name) or the first one discovery reports.
inline std::string topic_type(transport::Participant& p, const std::string& topic, const std::string& given, double wait) {
  if (!given.empty()) {
    auto t = transport::dds_type_name(given);
    if (!t) throw std::invalid_argument("--type " + given + " is not a ROS type name (pkg/msg/Name)");
    return *t;
  }
  const std::string dds = transport::dds_topic_name(topic);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  while (!runtime::stop_requested() && std::chrono::steady_clock::now() < until) {
    for (const auto& t : p.topics())
      if (t.topic == dds && t.writers > 0) return t.type;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  throw std::runtime_error("no publisher of " + topic + " seen within " + std::to_string(wait) +
                           " s (give --type to wait for one)");
}

inline std::string ros_type_or_raw(const std::string& dds_type) {
  auto r = transport::ros_type_name(dds_type);
  return r ? *r : dds_type;
}

}  // namespace ndtloc::tools
