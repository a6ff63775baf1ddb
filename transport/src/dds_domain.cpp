#include "dds_domain.hpp"

#include <algorithm>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"

namespace ndtloc::transport::detail {

using eprosima::fastrtps::types::ReturnCode_t;

Guid guid_of(const rtps::GUID_t& guid) {
  Guid g{};
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), g.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), g.begin() + 12);
  return g;
}

rtps::GUID_t fastdds_guid(const Guid& g) {
  rtps::GUID_t out;
  std::copy(g.begin(), g.begin() + 12, std::begin(out.guidPrefix.value));
  std::copy(g.begin() + 12, g.end(), std::begin(out.entityId.value));
  return out;
}

std::array<std::uint8_t, 24> gid_of(const rtps::GUID_t& guid) {
  std::array<std::uint8_t, 24> g{};
  const Guid id = guid_of(guid);
  std::copy(id.begin(), id.end(), g.begin());
  return g;
}

Domain::~Domain() {
  if (!participant) return;
  participant->set_listener(nullptr);
  participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

template <class Proxy>
void Domain::note_endpoint(const Proxy& proxy, bool removed, bool writer) {
  std::lock_guard lock(seen_mutex);
  if (removed)
    seen.erase(proxy.guid());
  else
    seen[proxy.guid()] = {proxy.topicName().to_string(), proxy.typeName().to_string(), writer};
}

void Domain::on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) {
  note_endpoint(info.info, info.status == rtps::WriterDiscoveryInfo::DISCOVERY_STATUS::REMOVED_WRITER, true);
}

void Domain::on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) {
  note_endpoint(info.info, info.status == rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS::REMOVED_READER, false);
}

dds::Topic* Domain::acquire_topic(const std::string& name, dds::TypeSupport type) {
  const std::string type_name = type.get_type_name();
  if (!types.count(type_name)) {
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("dds: cannot register type " + type_name);
    types.emplace(type_name, type);
  }
  auto it = topics.find(name);
  if (it != topics.end()) {
    if (it->second.first->get_type_name() != type_name)
      throw std::invalid_argument("dds: topic " + name + " already has type " + it->second.first->get_type_name() +
                                  ", not " + type_name);
    ++it->second.second;
    return it->second.first;
  }
  dds::Topic* topic = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (!topic) throw std::runtime_error("dds: cannot create topic " + name + " (" + type_name + ")");
  topics.emplace(name, std::pair{topic, 1});
  return topic;
}

void Domain::release_topic(dds::Topic* topic) {
  auto it = topics.find(topic->get_name());
  if (it == topics.end() || --it->second.second > 0) return;
  participant->delete_topic(topic);
  topics.erase(it);
}

void Domain::announce_node() {
  if (!discovery_writer) return;
  rmw_dds_common::msg::ParticipantEntitiesInfo info;
  info.gid().data(gid_of(participant->guid()));
  rmw_dds_common::msg::NodeEntitiesInfo node;
  node.node_namespace(options.node_namespace);
  node.node_name(options.node_name);
  for (const auto& g : reader_gids) {
    rmw_dds_common::msg::Gid gid;
    gid.data(g);
    node.reader_gid_seq().push_back(gid);
  }
  for (const auto& g : writer_gids) {
    rmw_dds_common::msg::Gid gid;
    gid.data(g);
    node.writer_gid_seq().push_back(gid);
  }
  info.node_entities_info_seq().push_back(std::move(node));
  discovery_writer->write(&info);
}

}  // namespace ndtloc::transport::detail
