#include "ndtloc/viewer/foxglove.hpp"

#include <cstring>

#include <nlohmann/json.hpp>

namespace ndtloc::viewer::foxglove {

using nlohmann::json;

std::string server_info(std::string_view name, std::span<const std::string> capabilities, std::string_view session_id) {
  json j = {{"op", "serverInfo"},
            {"name", name},
            {"capabilities", json::array()},
            {"supportedEncodings", json::array({"cdr"})},
            {"metadata", json::object()},
            {"sessionId", session_id}};
  for (const auto& c : capabilities) j["capabilities"].push_back(c);
  return j.dump();
}

std::string advertise(std::span<const Channel> channels) {
  json list = json::array();
  for (const Channel& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string unadvertise(std::span<const std::uint32_t> channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", std::vector<std::uint32_t>(channel_ids.begin(), channel_ids.end())}}.dump();
}

std::string status(StatusLevel level, std::string_view message) {
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump();
}

namespace {
template <class T>
void put_le(std::byte* out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out[i] = static_cast<std::byte>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff);
}
}  // namespace

std::array<std::byte, kMessageDataHeader> message_data_header(std::uint32_t subscription_id, std::uint64_t timestamp_ns) {
  std::array<std::byte, kMessageDataHeader> h{};
  h[0] = std::byte{0x01};
  put_le(h.data() + 1, subscription_id);
  put_le(h.data() + 5, timestamp_ns);
  return h;
}

std::array<std::byte, 9> time_frame(std::uint64_t timestamp_ns) {
  std::array<std::byte, 9> f{};
  f[0] = std::byte{0x02};
  put_le(f.data() + 1, timestamp_ns);
  return f;
}

namespace {

// A JSON unsigned 32-bit integer field, or an error naming it.
bool u32_field(const json& j, const char* name, std::uint32_t& out, std::string& error) {
  const auto it = j.find(name);
  if (it == j.end() || !it->is_number_unsigned() || it->get<std::uint64_t>() > 0xffffffffu) {
    error = std::string("'") + name + "' is not an unsigned 32-bit integer";
    return false;
  }
  out = it->get<std::uint32_t>();
  return true;
}

}  // namespace

std::optional<ClientMessage> parse_client_message(std::string_view text, std::string& error) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return error = "not JSON", std::nullopt;
  if (!j.is_object()) return error = "not a JSON object", std::nullopt;
  const auto op = j.find("op");
  if (op == j.end() || !op->is_string()) return error = "no 'op' string", std::nullopt;
  const std::string name = op->get<std::string>();
  if (name == "subscribe") {
    const auto subs = j.find("subscriptions");
    if (subs == j.end() || !subs->is_array()) return error = "subscribe: no 'subscriptions' array", std::nullopt;
    Subscribe s;
    for (const json& e : *subs) {
      Subscription sub;
      if (!e.is_object() || !u32_field(e, "id", sub.id, error) || !u32_field(e, "channelId", sub.channel_id, error)) {
        if (!e.is_object()) error = "a subscription is not an object";
        error = "subscribe: " + error;
        return std::nullopt;
      }
      s.subscriptions.push_back(sub);
    }
    return s;
  }
  if (name == "unsubscribe") {
    const auto ids = j.find("subscriptionIds");
    if (ids == j.end() || !ids->is_array()) return error = "unsubscribe: no 'subscriptionIds' array", std::nullopt;
    Unsubscribe u;
    for (const json& e : *ids) {
      if (!e.is_number_unsigned() || e.get<std::uint64_t>() > 0xffffffffu)
        return error = "unsubscribe: a subscription id is not an unsigned 32-bit integer", std::nullopt;
      u.subscription_ids.push_back(e.get<std::uint32_t>());
    }
    return u;
  }
  return UnknownOp{name};
}

}  // namespace ndtloc::viewer::foxglove
