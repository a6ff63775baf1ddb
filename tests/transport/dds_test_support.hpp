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

}  // namespace ndtloc::testing
