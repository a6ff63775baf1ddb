// Code that must handle "any message type ndtloc speaks" given a DDS type name at run time (topic
// echo, bag play and record): the one dispatch over NDTLOC_TOPIC_MESSAGES.
#pragma once

#include <string_view>
#include <type_traits>

#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"

namespace ndtloc::transport {

// Calls f(std::type_identity<T>{}) with the message type whose DDS name is `dds_type`.
template <class F>
bool with_message_type(std::string_view dds_type, F&& f) {
#define NDTLOC_DISPATCH(T, ros)                 \
  if (dds_type == *dds_type_name(ros)) { \
    f(std::type_identity<T>{});                 \
    return true;                                \
  }
  NDTLOC_TOPIC_MESSAGES(NDTLOC_DISPATCH)
#undef NDTLOC_DISPATCH
  return false;
}

}  // namespace ndtloc::transport
