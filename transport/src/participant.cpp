#include "ndtloc/transport/participant.hpp"

#include <algorithm>
#include <charconv>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "builtin_interfaces/msg/TimePubSubTypes.h"
#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "diagnostic_msgs/msg/DiagnosticStatusPubSubTypes.h"
#include "diagnostic_msgs/msg/KeyValuePubSubTypes.h"
#include "geometry_msgs/msg/PointPubSubTypes.h"
#include "geometry_msgs/msg/PosePubSubTypes.h"
#include "geometry_msgs/msg/PoseWithCovariancePubSubTypes.h"
#include "geometry_msgs/msg/PoseWithCovarianceStampedPubSubTypes.h"
#include "geometry_msgs/msg/QuaternionPubSubTypes.h"
#include "geometry_msgs/msg/TransformPubSubTypes.h"
#include "geometry_msgs/msg/TransformStampedPubSubTypes.h"
#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "geometry_msgs/msg/TwistWithCovariancePubSubTypes.h"
#include "geometry_msgs/msg/Vector3PubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/NavSatFixPubSubTypes.h"
#include "sensor_msgs/msg/NavSatStatusPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "sensor_msgs/msg/PointFieldPubSubTypes.h"
#include "std_msgs/msg/HeaderPubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace ndtloc::transport {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;        // GUIDs, discovery info, memory policies
namespace transports = eprosima::fastdds::rtps;   // transport descriptors
using eprosima::fastrtps::types::ReturnCode_t;

// The generated PubSubType of each message: MessageName -> MessageNamePubSubType.
template <class Message>
struct PubSubTypeOf;
#define NDTLOC_PUBSUB(T, ros)          \
  template <>                          \
  struct PubSubTypeOf<T> {             \
    using type = T##PubSubType;        \
  };
NDTLOC_TOPIC_MESSAGES(NDTLOC_PUBSUB)
#undef NDTLOC_PUBSUB

ParticipantOptions ParticipantOptions::from_environment(std::string node_name) {
  ParticipantOptions o;
  o.node_name = std::move(node_name);
  if (const char* d = std::getenv("ROS_DOMAIN_ID"); d && *d) {
    const std::string_view s(d);
    int id = -1;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), id);
    // 232 is the largest domain id whose ports fit in 16 bits with the default port mapping.
    if (ec != std::errc() || end != s.data() + s.size() || id < 0 || id > 232)
      throw std::invalid_argument("ROS_DOMAIN_ID='" + std::string(s) + "' is not a domain id (0..232)");
    o.domain_id = id;
  }
  if (const char* l = std::getenv("ROS_LOCALHOST_ONLY"); l && std::string_view(l) == "1") o.localhost_only = true;
  return o;
}

namespace detail {

std::array<std::uint8_t, 24> gid_of(const rtps::GUID_t& guid) {
  std::array<std::uint8_t, 24> g{};
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), g.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), g.begin() + 12);
  return g;
}

// What discovery has told us about one remote or local endpoint.
struct SeenEndpoint {
  std::string topic, type;
  bool writer = false;
};

struct Domain : dds::DomainParticipantListener {
  ParticipantOptions options;
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;

  // `mutex` guards our entities and is held while calling into Fast DDS; discovery callbacks come on
  // Fast DDS' own threads, possibly while it holds its locks, so they take only `seen_mutex`.
  mutable std::mutex mutex, seen_mutex;
  std::map<std::string, dds::TypeSupport> types;                // by DDS type name
  std::map<std::string, std::pair<dds::Topic*, int>> topics;    // by DDS name: topic, users
  std::map<rtps::GUID_t, SeenEndpoint> seen;                    // discovery
  std::vector<std::array<std::uint8_t, 24>> reader_gids, writer_gids;  // ours, for ros_discovery_info
  dds::DataWriter* discovery_writer = nullptr;

  ~Domain() override {
    if (!participant) return;
    participant->set_listener(nullptr);
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard lock(seen_mutex);
    using S = rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == S::REMOVED_WRITER)
      seen.erase(info.info.guid());
    else
      seen[info.info.guid()] = {info.info.topicName().to_string(), info.info.typeName().to_string(), true};
  }
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    std::lock_guard lock(seen_mutex);
    using S = rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == S::REMOVED_READER)
      seen.erase(info.info.guid());
    else
      seen[info.info.guid()] = {info.info.topicName().to_string(), info.info.typeName().to_string(), false};
  }

  // A topic of this name and type, made on first use (caller holds the mutex).
  template <class Message>
  dds::Topic* acquire_topic(const std::string& name) {
    dds::TypeSupport type(new typename PubSubTypeOf<Message>::type());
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
  void release_topic(dds::Topic* topic) {
    auto it = topics.find(topic->get_name());
    if (it == topics.end() || --it->second.second > 0) return;
    participant->delete_topic(topic);
    topics.erase(it);
  }

  // ros_discovery_info: this participant's one node and its endpoints (caller holds the mutex).
  void announce_node() {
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
};

// The ROS 2 profile onto a Fast DDS writer or reader QoS (both have the same policies).
template <class EndpointQos>
EndpointQos endpoint_qos(EndpointQos e, const Qos& q) {
  e.reliability().kind =
      q.reliability == Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  e.durability().kind =
      q.durability == Durability::TransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  e.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  e.history().depth = q.depth;
  // As rmw_fastrtps: messages of any size (the preallocated mode refuses a big PointCloud2).
  e.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  e.data_sharing().off();
  return e;
}

dds::DataWriterQos writer_qos(const Qos& q) {
  dds::DataWriterQos w = endpoint_qos(dds::DATAWRITER_QOS_DEFAULT, q);
  // A reliable writer whose readers fall behind waits at most this long, then drops the oldest.
  w.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100'000'000);
  return w;
}

dds::DataReaderQos reader_qos(const Qos& q) { return endpoint_qos(dds::DATAREADER_QOS_DEFAULT, q); }

// One writer or reader; unregisters on destruction (the reader before its listener).
struct Endpoint {
  std::shared_ptr<Domain> domain;
  dds::Topic* topic = nullptr;
  dds::DataWriter* writer = nullptr;
  dds::DataReader* reader = nullptr;
  std::unique_ptr<dds::DataReaderListener> listener;
  std::array<std::uint8_t, 24> gid{};

  ~Endpoint() {
    if (!topic) return;  // creation failed before anything was made
    std::lock_guard lock(domain->mutex);
    if (writer) domain->publisher->delete_datawriter(writer);
    if (reader) domain->subscriber->delete_datareader(reader);
    auto& gids = writer ? domain->writer_gids : domain->reader_gids;
    gids.erase(std::remove(gids.begin(), gids.end(), gid), gids.end());
    domain->release_topic(topic);
    domain->announce_node();
  }
  std::size_t matched() const {
    if (writer) {
      dds::PublicationMatchedStatus s;
      writer->get_publication_matched_status(s);
      return static_cast<std::size_t>(s.current_count);
    }
    dds::SubscriptionMatchedStatus s;
    reader->get_subscription_matched_status(s);
    return static_cast<std::size_t>(s.current_count);
  }
  bool wait_matched(std::size_t count, std::chrono::milliseconds timeout) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (matched() < count) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }
};

template <class Message>
struct ReaderListener : dds::DataReaderListener {
  typename Reader<Message>::Callback callback;
  Message sample;  // reused: large messages keep their buffers between samples

  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ReceiveInfo r;
      r.source_timestamp_ns = info.source_timestamp.to_ns();
      r.reception_timestamp_ns = info.reception_timestamp.to_ns();
      callback(sample, r);
    }
  }
};

std::string dds_name(std::string_view topic) {
  if (topic.substr(0, 4) == "dds:") return std::string(topic.substr(4));
  return dds_topic_name(topic);
}

void add_security(dds::DomainParticipantQos& qos, const std::string& enclave) {
  namespace fs = std::filesystem;
  const fs::path dir(enclave);
  auto file = [&](const char* name) {
    const fs::path p = dir / name;
    if (!fs::is_regular_file(p))
      throw std::runtime_error("dds security: enclave " + enclave + " has no " + name);
    return "file://" + fs::absolute(p).string();
  };
  auto& props = qos.properties().properties();
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file("identity_ca.cert.pem"));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file("cert.pem"));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file("key.pem"));
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("permissions_ca.cert.pem"));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s"));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace detail

Participant::Participant(ParticipantOptions options) : domain_(std::make_shared<detail::Domain>()) {
  auto& d = *domain_;
  d.options = std::move(options);
  const ParticipantOptions& o = d.options;
  auto* factory = dds::DomainParticipantFactory::get_instance();
  // Every sample goes through a transport, even to a reader of this process: with Fast DDS'
  // intraprocess delivery a reader's callback would run on the writer's thread, and a slow reader
  // would hold up a best-effort writer. (A process-wide setting; the profiles file may not undo it.)
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  if (!o.profiles_file.empty()) {
    if (factory->load_XML_profiles_file(o.profiles_file) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("dds: cannot load the Fast DDS profiles file " + o.profiles_file);
    if (!o.profile.empty() && factory->get_participant_qos_from_profile(o.profile, qos) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("dds: no participant profile '" + o.profile + "' in " + o.profiles_file);
    if (o.profile.empty()) factory->get_default_participant_qos(qos);
  }
  qos.name(o.node_name);
  const std::string enclave = "enclave=/;";  // what a ROS 2 participant announces
  qos.user_data().data_vec(std::vector<rtps::octet>(enclave.begin(), enclave.end()));
  if (o.transport != TransportMode::Default || o.localhost_only) {
    qos.transport().use_builtin_transports = false;
    if (o.transport != TransportMode::SharedMemory) {
      auto udp = std::make_shared<transports::UDPv4TransportDescriptor>();
      if (o.localhost_only) udp->interfaceWhiteList.emplace_back("127.0.0.1");
      qos.transport().user_transports.push_back(udp);
    }
    if (o.transport != TransportMode::Udp)
      qos.transport().user_transports.push_back(std::make_shared<transports::SharedMemTransportDescriptor>());
  }
  if (!o.security_enclave.empty()) detail::add_security(qos, o.security_enclave);

  const dds::StatusMask discovery_only = dds::StatusMask::none();
  d.participant = factory->create_participant(o.domain_id, qos, &d, discovery_only);
  if (!d.participant)
    throw std::runtime_error("dds: cannot create a participant on domain " + std::to_string(o.domain_id) +
                             (o.security_enclave.empty() ? "" : " (check the security enclave " + o.security_enclave + ")"));
  d.publisher = d.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  d.subscriber = d.participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!d.publisher || !d.subscriber) throw std::runtime_error("dds: cannot create a publisher or subscriber");

  std::lock_guard lock(d.mutex);
  dds::Topic* info = d.acquire_topic<rmw_dds_common::msg::ParticipantEntitiesInfo>("ros_discovery_info");
  d.discovery_writer = d.publisher->create_datawriter(info, detail::writer_qos(Qos::latched()));
  d.announce_node();
}

Participant::~Participant() = default;

const ParticipantOptions& Participant::options() const { return domain_->options; }

template <class Message>
Writer<Message> Participant::writer(std::string_view topic, const Qos& qos) {
  auto e = std::make_shared<detail::Endpoint>();
  e->domain = domain_;
  std::lock_guard lock(domain_->mutex);
  e->topic = domain_->acquire_topic<Message>(detail::dds_name(topic));
  e->writer = domain_->publisher->create_datawriter(e->topic, detail::writer_qos(qos));
  if (!e->writer) {
    domain_->release_topic(e->topic);
    e->topic = nullptr;
    throw std::runtime_error("dds: cannot create a writer on " + std::string(topic));
  }
  e->gid = detail::gid_of(e->writer->guid());
  domain_->writer_gids.push_back(e->gid);
  domain_->announce_node();
  return Writer<Message>(std::move(e));
}

template <class Message>
Reader<Message> Participant::reader(std::string_view topic, const Qos& qos,
                                    typename Reader<Message>::Callback on_message) {
  auto e = std::make_shared<detail::Endpoint>();
  e->domain = domain_;
  auto listener = std::make_unique<detail::ReaderListener<Message>>();
  listener->callback = std::move(on_message);
  std::lock_guard lock(domain_->mutex);
  e->topic = domain_->acquire_topic<Message>(detail::dds_name(topic));
  e->reader = domain_->subscriber->create_datareader(e->topic, detail::reader_qos(qos), listener.get(),
                                                     dds::StatusMask::data_available());
  if (!e->reader) {
    domain_->release_topic(e->topic);
    e->topic = nullptr;
    throw std::runtime_error("dds: cannot create a reader on " + std::string(topic));
  }
  e->listener = std::move(listener);
  e->gid = detail::gid_of(e->reader->guid());
  domain_->reader_gids.push_back(e->gid);
  domain_->announce_node();
  return Reader<Message>(std::move(e));
}

std::vector<TopicInfo> Participant::topics() const {
  std::lock_guard lock(domain_->seen_mutex);
  std::map<std::pair<std::string, std::string>, TopicInfo> by_name;
  for (const auto& [guid, s] : domain_->seen) {
    TopicInfo& t = by_name[{s.topic, s.type}];
    t.topic = s.topic, t.type = s.type;
    (s.writer ? t.writers : t.readers)++;
  }
  std::vector<TopicInfo> out;
  for (auto& [k, t] : by_name) out.push_back(std::move(t));
  return out;
}

std::vector<std::uint8_t> Participant::gid() const {
  const auto g = detail::gid_of(domain_->participant->guid());
  return {g.begin(), g.end()};
}

template <class Message>
bool Writer<Message>::write(const Message& message) {
  return endpoint_ && endpoint_->writer->write(const_cast<Message*>(&message));
}
template <class Message>
std::size_t Writer<Message>::matched() const {
  return endpoint_ ? endpoint_->matched() : 0;
}
template <class Message>
bool Writer<Message>::wait_for_readers(std::size_t count, std::chrono::milliseconds timeout) const {
  return endpoint_ && endpoint_->wait_matched(count, timeout);
}
template <class Message>
std::size_t Reader<Message>::matched() const {
  return endpoint_ ? endpoint_->matched() : 0;
}
template <class Message>
bool Reader<Message>::wait_for_writers(std::size_t count, std::chrono::milliseconds timeout) const {
  return endpoint_ && endpoint_->wait_matched(count, timeout);
}

template <class Message>
std::size_t serialized_size(const Message& message) {
  typename PubSubTypeOf<Message>::type type;
  return type.getSerializedSizeProvider(const_cast<Message*>(&message))();
}

#define NDTLOC_INSTANTIATE(T, ros)                                                          \
  template std::size_t serialized_size<T>(const T&);                                        \
  template class Writer<T>;                                                                 \
  template class Reader<T>;                                                                 \
  template Writer<T> Participant::writer<T>(std::string_view, const Qos&);                  \
  template Reader<T> Participant::reader<T>(std::string_view, const Qos&, Reader<T>::Callback);
NDTLOC_TOPIC_MESSAGES(NDTLOC_INSTANTIATE)
#undef NDTLOC_INSTANTIATE

}  // namespace ndtloc::transport
