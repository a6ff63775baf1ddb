#include "ndtloc/transport/ros_graph.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "ndtloc/transport/names.hpp"

namespace ndtloc::transport {

RosDistro ros_distro_from_name(std::string_view name) {
  for (std::string_view n : {"foxy", "galactic", "humble"})
    if (name == n) return RosDistro::Humble;
  for (std::string_view n : {"iron", "jazzy", "kilted", "lyrical", "rolling"})
    if (name == n) return RosDistro::Jazzy;
  throw std::invalid_argument("ROS_DISTRO='" + std::string(name) +
                              "' is not a ROS 2 distribution ndtloc knows (foxy, galactic, humble: 24-byte gids; iron, "
                              "jazzy, kilted, lyrical, rolling: 16-byte gids and type hashes)");
}

std::string_view name_of(RosDistro distro) { return distro == RosDistro::Humble ? "humble" : "jazzy"; }

std::vector<std::uint8_t> ros_gid(const Guid& guid, RosDistro distro) {
  std::vector<std::uint8_t> gid(distro == RosDistro::Humble ? 24 : 16, 0);
  std::copy(guid.begin(), guid.end(), gid.begin());
  return gid;
}

namespace {

// XCDR1 little endian, aligned from the end of the encapsulation header.
struct CdrWriter {
  std::vector<std::byte> out{std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}};
  void align4() {
    while ((out.size() - 4) % 4) out.push_back(std::byte{0});
  }
  void u32(std::uint32_t v) {
    align4();
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xFF));
  }
  void bytes(const std::vector<std::uint8_t>& b) {
    for (auto v : b) out.push_back(static_cast<std::byte>(v));
  }
  void bounded_string(const std::string& s) {
    if (s.size() > 256) throw std::invalid_argument("ros_discovery_info: '" + s + "' is longer than 256 characters");
    u32(static_cast<std::uint32_t>(s.size() + 1));  // the length counts the terminating NUL
    for (char c : s) out.push_back(static_cast<std::byte>(c));
    out.push_back(std::byte{0});
  }
};

}  // namespace

std::vector<std::byte> participant_entities_cdr(const Guid& participant, const std::vector<NodeEntities>& nodes,
                                                RosDistro distro) {
  CdrWriter w;
  w.bytes(ros_gid(participant, distro));
  w.u32(static_cast<std::uint32_t>(nodes.size()));
  for (const NodeEntities& n : nodes) {
    w.bounded_string(n.node_namespace);
    w.bounded_string(n.node_name);
    for (const auto* gids : {&n.readers, &n.writers}) {
      w.u32(static_cast<std::uint32_t>(gids->size()));
      for (const Guid& g : *gids) w.bytes(ros_gid(g, distro));
    }
  }
  return w.out;
}

std::string endpoint_user_data(std::string_view ros_type, RosDistro distro) {
  if (distro == RosDistro::Humble) return {};
  // A service's request and reply topics both carry the service type's hash (rmw_fastrtps).
  if (ros_type.find("/srv/") != std::string_view::npos) {
    for (std::string_view suffix : {"_Request", "_Response"})
      if (ros_type.size() > suffix.size() && ros_type.substr(ros_type.size() - suffix.size()) == suffix) {
        ros_type.remove_suffix(suffix.size());
        break;
      }
  }
  const std::string_view hash = ros_type_hash(ros_type);
  return hash.empty() ? std::string() : "typehash=" + std::string(hash) + ";";
}

std::string type_hash_of_user_data(std::string_view user_data) {
  // key=value; pairs (REP-2016), the key at the start or after a ';'.
  for (std::size_t at = 0; at < user_data.size();) {
    const std::size_t end = std::min(user_data.find(';', at), user_data.size());
    const std::string_view pair = user_data.substr(at, end - at);
    constexpr std::string_view key = "typehash=";
    if (pair.substr(0, key.size()) == key) {
      const std::string_view value = pair.substr(key.size());
      const bool hex = value.size() == 7 + 64 && value.substr(0, 7) == "RIHS01_" &&
                       std::all_of(value.begin() + 7, value.end(), [](char c) {
                         return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
                       });
      return hex ? std::string(value) : std::string();
    }
    at = end + 1;
  }
  return {};
}

}  // namespace ndtloc::transport
