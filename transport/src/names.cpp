#include "ndtloc/transport/names.hpp"

#include <cctype>
#include <map>
#include <stdexcept>

#include "ndtloc_type_hashes.hpp"

namespace ndtloc::transport {
namespace {

bool valid_token(std::string_view t) {
  if (t.empty() || std::isdigit(static_cast<unsigned char>(t.front()))) return false;
  for (char c : t)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

}  // namespace

std::string dds_topic_name(std::string_view ros_topic) {
  std::string_view name = ros_topic;
  if (!name.empty() && name.front() == '/') name.remove_prefix(1);
  if (name.empty()) throw std::invalid_argument("topic name is empty");
  for (std::size_t start = 0;;) {
    const std::size_t slash = name.find('/', start);
    const std::string_view token = name.substr(start, slash == std::string_view::npos ? slash : slash - start);
    if (!valid_token(token))
      throw std::invalid_argument("topic name '" + std::string(ros_topic) + "' is not a ROS name (token '" +
                                  std::string(token) + "')");
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  return "rt/" + std::string(name);
}

ServiceTopics dds_service_topics(std::string_view ros_service) {
  const std::string name = dds_topic_name(ros_service).substr(3);
  return {"rq/" + name + "Request", "rr/" + name + "Reply"};
}

std::optional<std::string> ros_topic_name(std::string_view dds_topic) {
  if (dds_topic.size() <= 3 || dds_topic.substr(0, 3) != "rt/") return std::nullopt;
  return "/" + std::string(dds_topic.substr(3));
}

std::optional<std::string> dds_type_name(std::string_view ros_type) {
  const std::size_t a = ros_type.find('/'), b = ros_type.rfind('/');
  if (a == std::string_view::npos || a == b) return std::nullopt;
  const std::string_view pkg = ros_type.substr(0, a), kind = ros_type.substr(a + 1, b - a - 1),
                         name = ros_type.substr(b + 1);
  if (!valid_token(pkg) || !valid_token(kind) || !valid_token(name)) return std::nullopt;
  return std::string(pkg) + "::" + std::string(kind) + "::dds_::" + std::string(name) + "_";
}

std::optional<std::string> ros_type_name(std::string_view dds_type) {
  // pkg::msg::dds_::Name_
  const std::size_t a = dds_type.find("::");
  if (a == std::string_view::npos) return std::nullopt;
  const std::size_t b = dds_type.find("::", a + 2);
  if (b == std::string_view::npos || dds_type.substr(b, 8) != "::dds_::") return std::nullopt;
  const std::string_view name = dds_type.substr(b + 8);
  if (name.size() < 2 || name.back() != '_') return std::nullopt;
  return std::string(dds_type.substr(0, a)) + "/" + std::string(dds_type.substr(a + 2, b - a - 2)) + "/" +
         std::string(name.substr(0, name.size() - 1));
}

std::string_view ros_type_hash(std::string_view ros_type) {
#define NDTLOC_HASH_ENTRY(type, hash) {type, hash},
  static const std::map<std::string_view, std::string_view> hashes{NDTLOC_TYPE_HASHES(NDTLOC_HASH_ENTRY)};
#undef NDTLOC_HASH_ENTRY
  const auto it = hashes.find(ros_type);
  return it == hashes.end() ? std::string_view() : it->second;
}

}  // namespace ndtloc::transport
