// The ROS 2 messages of transport/messages.hpp as JSON trees, field names as in the .msg files, for
// `ndtloc topic echo`. Arrays longer than `max_array` print as "<sequence type: T, length: N>", as
// `ros2 topic echo --no-arr` does.
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "ndtloc/transport/messages.hpp"

namespace ndtloc::tools {

struct JsonOptions {
  std::size_t max_array = 64;
};

#define NDTLOC_DECLARE_TO_JSON(T, ros) nlohmann::ordered_json to_json(const T& m, const JsonOptions& o);
NDTLOC_TOPIC_MESSAGES(NDTLOC_DECLARE_TO_JSON)
#undef NDTLOC_DECLARE_TO_JSON

// The tree as `ros2 topic echo` prints it: YAML-like, nested keys indented by two spaces.
std::string to_yaml(const nlohmann::ordered_json& tree);

}  // namespace ndtloc::tools
