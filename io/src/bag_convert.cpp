#include "ndtloc/io/bag_convert.hpp"

#include <optional>

#include "ndtloc/io/ros_messages.hpp"

namespace ndtloc::io {

ConvertReport convert_to_mcap(BagReader& in, McapWriter& out, const std::function<void(std::uint64_t, std::uint64_t)>& progress) {
  const BagSummary& s = in.summary();
  ConvertReport report;
  struct Route {
    std::optional<std::uint16_t> channel;  // none: skipped
    msg::Type type = msg::Type::Unknown;
    bool transcode = false;
  };
  std::vector<Route> routes(s.topics.size());
  for (std::size_t i = 0; i < s.topics.size(); ++i) {
    const BagTopic& t = s.topics[i];
    Route& r = routes[i];
    r.type = msg::type_of(t.type);
    McapChannel c;
    c.topic = t.name;
    c.type = ros2_type_name(t.type);
    c.offered_qos = t.offered_qos;
    if (t.encoding == MessageEncoding::Cdr) {
      const bool own = t.definition.empty() || t.definition_encoding != "ros2msg";
      c.schema = own ? msg::ros2msg_definition(r.type) : t.definition;
      if (c.schema.empty()) c.schema_encoding.clear();  // a type nobody defined: no schema, bytes still copied
    } else if (t.encoding == MessageEncoding::Ros1 && r.type != msg::Type::Unknown) {
      c.schema = msg::ros2msg_definition(r.type);
      r.transcode = true;
    } else {
      report.skipped_topics.push_back(t.name + " (" + t.type + "): " +
                                      (t.encoding == MessageEncoding::Ros1 ? "a ROS 1 type ndtloc does not convert" : "encoding '" + t.encoding_name + "' is not CDR"));
      continue;
    }
    if (c.schema_encoding.empty()) c.type.clear();
    r.channel = out.add_channel(c);
  }
  BagMessage m;
  std::vector<std::byte> cdr;
  std::uint64_t done = 0;
  while (in.next(m)) {
    const Route& r = routes[m.topic];
    if (++done % 1024 == 0 && progress) progress(done, s.messages);
    if (!r.channel) {
      ++report.skipped_messages;
      continue;
    }
    if (r.transcode) {
      msg::transcode(r.type, m.data, MessageEncoding::Ros1, MessageEncoding::Cdr, cdr);
      out.write(*r.channel, m.log_time_ns, m.publish_time_ns, cdr);
    } else {
      out.write(*r.channel, m.log_time_ns, m.publish_time_ns, m.data);
    }
    ++report.written;
  }
  if (progress) progress(done, s.messages);
  return report;
}

}  // namespace ndtloc::io
