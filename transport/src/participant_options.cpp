// A participant's options from the environment, as a ROS 2 node takes them.
#include <charconv>
#include <cstdlib>
#include <stdexcept>

#include "ndtloc/transport/participant.hpp"

namespace ndtloc::transport {

ParticipantOptions ParticipantOptions::from_environment(std::string node_name) {
  ParticipantOptions o;
  o.node_name = std::move(node_name);
  if (const char* d = std::getenv("ROS_DOMAIN_ID"); d && *d) {
    const std::string_view s(d);
    int id = -1;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), id);
    // 232 is the largest domain id whose ports fit in 16 bits with the default port mapping.
    if (ec != std::errc() || end != s.data() + s.size() || id < 0 || id > 232)
      throw std::invalid_argument("ROS_DOMAIN_ID='" + std::string(s) + "' is not a domain id (0..232)");
    o.domain_id = id;
  }
  if (const char* l = std::getenv("ROS_LOCALHOST_ONLY"); l && std::string_view(l) == "1") o.localhost_only = true;
  if (const char* r = std::getenv("ROS_DISTRO"); r && *r) o.ros_distro = ros_distro_from_name(r);
  const auto bytes = [](const char* name, std::uint32_t& out) {
    if (const char* v = std::getenv(name); v && *v) {
      const std::string_view s(v);
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
      if (ec != std::errc() || end != s.data() + s.size())
        throw std::invalid_argument(std::string(name) + "='" + std::string(s) + "' is not a number of bytes");
    }
  };
  bytes("NDTLOC_DDS_SOCKET_BUFFER", o.socket_buffer_bytes);
  bytes("NDTLOC_DDS_SHM_SEGMENT", o.shm_segment_bytes);
  return o;
}

}  // namespace ndtloc::transport
