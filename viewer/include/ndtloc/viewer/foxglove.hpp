// The foxglove.websocket.v1 protocol (github.com/foxglove/ws-protocol, docs/spec.md) as text and
// bytes: what our server says (serverInfo, advertise, unadvertise, status as JSON; message data and
// time as binary frames) and what it understands of a client (subscribe, unsubscribe). Foxglove,
// Lichtblick and our own page speak it; the payloads are our CDR bytes as they go on DDS.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace ndtloc::viewer::foxglove {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

// One topic as the server offers it.
struct Channel {
  std::uint32_t id = 0;
  std::string topic;                 // the ROS name, /localized_pose
  std::string encoding = "cdr";
  std::string schema_name;           // the ROS 2 type, geometry_msgs/msg/PoseWithCovarianceStamped
  std::string schema;                // its ros2msg definition (the type, then every type it uses)
  std::string schema_encoding = "ros2msg";
};

std::string server_info(std::string_view name, std::span<const std::string> capabilities, std::string_view session_id);
std::string advertise(std::span<const Channel> channels);
std::string unadvertise(std::span<const std::uint32_t> channel_ids);
enum class StatusLevel : int { Info = 0, Warning = 1, Error = 2 };
std::string status(StatusLevel level, std::string_view message);

// Binary frames, little-endian: message data is opcode 1, the client's subscription id, the
// message's receive time (ns since the epoch) and the payload after these 13 bytes; time is
// opcode 2 and the server's clock (ns).
inline constexpr std::size_t kMessageDataHeader = 13;
std::array<std::byte, kMessageDataHeader> message_data_header(std::uint32_t subscription_id, std::uint64_t timestamp_ns);
std::array<std::byte, 9> time_frame(std::uint64_t timestamp_ns);

struct Subscription {
  std::uint32_t id = 0, channel_id = 0;
  friend bool operator==(const Subscription&, const Subscription&) = default;
};
struct Subscribe {
  std::vector<Subscription> subscriptions;
};
struct Unsubscribe {
  std::vector<std::uint32_t> subscription_ids;
};
struct UnknownOp {  // an op this server does not take (client publishing, parameters, services)
  std::string op;
};
using ClientMessage = std::variant<Subscribe, Unsubscribe, UnknownOp>;

// A client's text message, or nullopt with `error` naming what is wrong (not JSON, not an object,
// no op, a field missing or of the wrong type).
std::optional<ClientMessage> parse_client_message(std::string_view text, std::string& error);

}  // namespace ndtloc::viewer::foxglove
