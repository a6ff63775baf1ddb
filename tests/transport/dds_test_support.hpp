// What the DDS tests share: a participant on loopback, on this process' test domain.
#pragma once

#include <string>

#include "ndtloc/transport/participant.hpp"
#include "test_support.hpp"

namespace ndtloc::testing {

inline transport::ParticipantOptions loopback(const std::string& node) {
  transport::ParticipantOptions o;
  o.node_name = node;
  o.domain_id = test_domain_id();
  o.localhost_only = true;
  return o;
}

#ifdef NDTLOC_CYCLONE_PEER
// The Cyclone DDS peer (tests/transport/cyclone_peer) on this process' test domain. On loopback: lo
// has no MULTICAST flag, so Cyclone would announce itself by unicast only every ~30 s; tell it
// multicast works there.
inline std::string cyclone_peer_command(const char* mode, int seconds) {
  return std::string("CYCLONEDDS_URI='<CycloneDDS><Domain id=\"any\"><General><Interfaces>"
                     "<NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/></Interfaces></General>"
                     "</Domain></CycloneDDS>' ") +
         NDTLOC_CYCLONE_PEER + " " + mode + " " + std::to_string(test_domain_id()) + " " + std::to_string(seconds);
}
#endif

}  // namespace ndtloc::testing
