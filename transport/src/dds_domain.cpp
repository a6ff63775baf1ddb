#include "dds_domain.hpp"

#include <algorithm>
#include <stdexcept>
#include <typeinfo>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "ndtloc/transport/messages.hpp"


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

Domain::~Domain() {
  if (!participant) return;
  participant->set_listener(nullptr);
  participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

template <class Proxy>
void Domain::note_endpoint(const Proxy& proxy, bool removed, bool writer) {
  std::lock_guard lock(seen_mutex);
  if (removed) {
    seen.erase(proxy.guid());
    return;
  }
  const auto& data = proxy.m_qos.m_userData.data_vec();
  const std::string user_data(data.begin(), data.end());
  seen[proxy.guid()] = {proxy.topicName().to_string(), proxy.typeName().to_string(), type_hash_of_user_data(user_data),
                        writer};
}

void Domain::on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) {
  note_endpoint(info.info, info.status == rtps::WriterDiscoveryInfo::DISCOVERY_STATUS::REMOVED_WRITER, true);
}

void Domain::on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) {
  note_endpoint(info.info, info.status == rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS::REMOVED_READER, false);
}

dds::Topic* Domain::acquire_topic(const std::string& name, dds::TypeSupport type) {
  const std::string type_name = type.get_type_name();
  if (const auto known = types.find(type_name); known == types.end()) {
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("dds: cannot register type " + type_name);
    types.emplace(type_name, type);
  } else if (typeid(*known->second.get()) != typeid(*type.get())) {
    // One type per name in a participant: samples of the other would be read as this one.
    throw std::invalid_argument("dds: " + type_name + " is used in another layout by this participant (" + name +
                                (options.ros_distro == RosDistro::Humble ? ": ROS_DISTRO=humble's ros_discovery_info)" : ")"));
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
  NodeEntities node;
  node.node_namespace = options.node_namespace;
  node.node_name = options.node_name;
  node.readers = readers;
  node.writers = writers;
  std::vector<std::byte> cdr = participant_entities_cdr(guid_of(participant->guid()), {node}, options.ros_distro);
  if (options.ros_distro == RosDistro::Humble) {  // no generated type for Humble's layout: the bytes
    discovery_writer->write(&cdr);
    return;
  }
  // Jazzy's is idl/'s: the generated type, so that a reader of ros_discovery_info in this
  // participant (`ndtloc topic echo ros_discovery_info`) shares it.
  rmw_dds_common::msg::ParticipantEntitiesInfo info;
  if (from_cdr(cdr, info)) discovery_writer->write(&info);
}

}  // namespace ndtloc::transport::detail
