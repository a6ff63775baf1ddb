// The Participant and its typed writers and readers, instantiated here for every message of
// messages.hpp (the one place that includes the generated PubSubTypes). The domain's state is in
// dds_domain, the QoS in dds_qos, security in dds_security, the environment in participant_options.
#include "ndtloc/transport/participant.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>

#include <algorithm>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/WriteParams.h>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "autoware_map_msgs/srv/GetDifferentialPointCloudMap_RequestPubSubTypes.h"
#include "autoware_map_msgs/srv/GetDifferentialPointCloudMap_ResponsePubSubTypes.h"
#include "autoware_map_msgs/srv/GetPartialPointCloudMap_RequestPubSubTypes.h"
#include "autoware_map_msgs/srv/GetPartialPointCloudMap_ResponsePubSubTypes.h"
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
#include "geometry_msgs/msg/TwistWithCovarianceStampedPubSubTypes.h"
#include "geometry_msgs/msg/AccelPubSubTypes.h"
#include "geometry_msgs/msg/AccelWithCovariancePubSubTypes.h"
#include "geometry_msgs/msg/AccelWithCovarianceStampedPubSubTypes.h"
#include "geometry_msgs/msg/Vector3PubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "dds_domain.hpp"
#include "dds_qos.hpp"
#include "raw_cdr_type.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"
#include "ndtloc/transport/ros_graph.hpp"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/LaserScanPubSubTypes.h"
#include "sensor_msgs/msg/NavSatFixPubSubTypes.h"
#include "sensor_msgs/msg/NavSatStatusPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "sensor_msgs/msg/PointFieldPubSubTypes.h"
#include "std_msgs/msg/HeaderPubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace ndtloc::transport {

namespace dds = eprosima::fastdds::dds;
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

namespace detail {

SampleId sample_id_of(const rtps::SampleIdentity& s) {
  return {guid_of(s.writer_guid()), (static_cast<std::int64_t>(s.sequence_number().high) << 32) |
                                        static_cast<std::int64_t>(s.sequence_number().low)};
}
rtps::SampleIdentity fastdds_sample_id(const SampleId& s) {
  rtps::SampleIdentity out;
  out.writer_guid(fastdds_guid(s.writer_guid));
  out.sequence_number(rtps::SequenceNumber_t(static_cast<std::int32_t>(s.sequence >> 32),
                                             static_cast<std::uint32_t>(s.sequence & 0xffffffff)));
  return out;
}

// The readers a writer is matched with, by GUID (Fast DDS 2.9 does not list them itself).
struct WriterListener : dds::DataWriterListener {
  mutable std::mutex mutex;
  std::set<rtps::GUID_t> readers;
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    std::lock_guard lock(mutex);
    if (s.current_count_change > 0) readers.insert(rtps::iHandle2GUID(s.last_subscription_handle));
    if (s.current_count_change < 0) readers.erase(rtps::iHandle2GUID(s.last_subscription_handle));
  }
  bool has(const rtps::GUID_t& g) const {
    std::lock_guard lock(mutex);
    return readers.count(g) > 0;
  }
};

// One writer or reader; unregisters on destruction (the endpoint before its listener).
struct Endpoint {
  std::shared_ptr<Domain> domain;
  dds::Topic* topic = nullptr;
  dds::DataWriter* writer = nullptr;
  dds::DataReader* reader = nullptr;
  std::unique_ptr<dds::DataReaderListener> listener;
  std::unique_ptr<WriterListener> writer_listener;
  Guid guid{};

  ~Endpoint() {
    if (!topic) return;  // creation failed before anything was made
    std::lock_guard lock(domain->mutex);
    if (writer) domain->publisher->delete_datawriter(writer);
    if (reader) domain->subscriber->delete_datareader(reader);
    auto& guids = writer ? domain->writers : domain->readers;
    guids.erase(std::remove(guids.begin(), guids.end(), guid), guids.end());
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
      r.sample = sample_id_of(info.sample_identity);
      r.related = sample_id_of(info.related_sample_identity);
      callback(sample, r);
    }
  }
};

std::string resolve(std::string_view name, const ParticipantOptions& options);

// The USER_DATA of an endpoint on this topic: its type hash, for the ROS 2 that expects one.
std::string user_data_of(const dds::Topic* topic, RosDistro distro) {
  const auto ros = ros_type_name(topic->get_type_name());
  return ros ? endpoint_user_data(*ros, distro) : std::string();
}

// Names compare as absolute ("imu" is "/imu" for a node in the root namespace).
std::string dds_name(std::string_view topic, const ParticipantOptions& options) {
  if (topic.substr(0, 4) == "dds:") return std::string(topic.substr(4));
  return dds_topic_name(resolve(topic, options));
}

std::string resolve(std::string_view name, const ParticipantOptions& options) {
  const auto absolute = [](std::string_view n) { return n.empty() || n.front() == '/' ? std::string(n) : "/" + std::string(n); };
  for (const auto& [from, to] : options.remaps)
    if (absolute(name) == absolute(from)) return absolute(to);
  return absolute(name);
}

}  // namespace detail

std::string socket_buffer_warning(const ParticipantOptions& o) {
  if (!o.socket_buffer_bytes || o.transport == TransportMode::SharedMemory) return {};
  for (const char* name : {"rmem_max", "wmem_max"}) {
    std::ifstream f(std::string("/proc/sys/net/core/") + name);
    long long limit = 0;
    if (!(f >> limit) || limit >= static_cast<long long>(o.socket_buffer_bytes)) continue;
    const std::string wanted = std::to_string(o.socket_buffer_bytes);
    return "net.core." + std::string(name) + " is " + std::to_string(limit) + " bytes, less than the " + wanted +
           " asked for the DDS sockets: large best-effort messages (LiDAR clouds) over UDP may be lost. Set: sudo "
           "sysctl -w net.core.rmem_max=" + wanted + " net.core.wmem_max=" + wanted;
  }
  return {};
}

Participant::Participant(ParticipantOptions options) : domain_(std::make_shared<detail::Domain>()) {
  auto& d = *domain_;
  d.options = std::move(options);
  const ParticipantOptions& o = d.options;
  auto* factory = dds::DomainParticipantFactory::get_instance();
  const dds::DomainParticipantQos qos = detail::participant_qos(o);

  const dds::StatusMask discovery_only = dds::StatusMask::none();
  d.participant = factory->create_participant(o.domain_id, qos, &d, discovery_only);
  if (!d.participant)
    throw std::runtime_error("dds: cannot create a participant on domain " + std::to_string(o.domain_id) +
                             (o.security_enclave.empty() ? "" : " (check the security enclave " + o.security_enclave + ")"));
  d.publisher = d.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  d.subscriber = d.participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!d.publisher || !d.subscriber) throw std::runtime_error("dds: cannot create a publisher or subscriber");

  std::lock_guard lock(d.mutex);
  // Its gids are 16 bytes (idl/, the generated type) or 24 for Humble (written as bytes).
  dds::TypeSupport info_type(new rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType());
  if (o.ros_distro == RosDistro::Humble)
    info_type.reset(new detail::RawCdrType(info_type.get_type_name(), info_type->m_typeSize + 8u * 1024));
  dds::Topic* info = d.acquire_topic("ros_discovery_info", info_type);
  d.discovery_writer =
      d.publisher->create_datawriter(info, detail::writer_qos(Qos::latched(), detail::user_data_of(info, o.ros_distro)));
  d.announce_node();
}

Participant::~Participant() = default;

const ParticipantOptions& Participant::options() const { return domain_->options; }

std::string Participant::resolve(std::string_view ros_name) const { return detail::resolve(ros_name, domain_->options); }

template <class Message>
Writer<Message> Participant::writer(std::string_view topic, const Qos& qos) {
  auto e = std::make_shared<detail::Endpoint>();
  e->domain = domain_;
  std::lock_guard lock(domain_->mutex);
  e->topic = domain_->acquire_topic(detail::dds_name(topic, domain_->options), dds::TypeSupport(new typename PubSubTypeOf<Message>::type()));
  e->writer_listener = std::make_unique<detail::WriterListener>();
  const std::string user_data = detail::user_data_of(e->topic, domain_->options.ros_distro);
  e->writer = domain_->publisher->create_datawriter(e->topic, detail::writer_qos(qos, user_data), e->writer_listener.get(),
                                                    dds::StatusMask::publication_matched());
  if (!e->writer) {
    domain_->release_topic(e->topic);
    e->topic = nullptr;
    throw std::runtime_error("dds: cannot create a writer on " + std::string(topic));
  }
  e->guid = detail::guid_of(e->writer->guid());
  domain_->writers.push_back(e->guid);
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
  e->topic = domain_->acquire_topic(detail::dds_name(topic, domain_->options), dds::TypeSupport(new typename PubSubTypeOf<Message>::type()));
  const std::string user_data = detail::user_data_of(e->topic, domain_->options.ros_distro);
  e->reader = domain_->subscriber->create_datareader(e->topic, detail::reader_qos(qos, user_data), listener.get(),
                                                     dds::StatusMask::data_available());
  if (!e->reader) {
    domain_->release_topic(e->topic);
    e->topic = nullptr;
    throw std::runtime_error("dds: cannot create a reader on " + std::string(topic));
  }
  e->listener = std::move(listener);
  e->guid = detail::guid_of(e->reader->guid());
  domain_->readers.push_back(e->guid);
  domain_->announce_node();
  return Reader<Message>(std::move(e));
}

std::vector<TopicInfo> Participant::topics() const {
  std::lock_guard lock(domain_->seen_mutex);
  std::map<std::pair<std::string, std::string>, TopicInfo> by_name;
  for (const auto& [guid, s] : domain_->seen) {
    TopicInfo& t = by_name[{s.topic, s.type}];
    t.topic = s.topic, t.type = s.type;
    if (t.type_hash.empty()) t.type_hash = s.type_hash;
    (s.writer ? t.writers : t.readers)++;
  }
  std::vector<TopicInfo> out;
  for (auto& [k, t] : by_name) out.push_back(std::move(t));
  return out;
}

std::vector<std::uint8_t> Participant::gid() const {
  return ros_gid(detail::guid_of(domain_->participant->guid()), domain_->options.ros_distro);
}

template <class Message>
bool Writer<Message>::write(const Message& message) {
  return endpoint_ && endpoint_->writer->write(const_cast<Message*>(&message));
}
template <class Message>
std::optional<SampleId> Writer<Message>::write(const Message& message, const SampleId& related) {
  if (!endpoint_) return std::nullopt;
  detail::rtps::WriteParams params;
  params.related_sample_identity(detail::fastdds_sample_id(related));
  if (!endpoint_->writer->write(const_cast<Message*>(&message), params)) return std::nullopt;
  return detail::sample_id_of(params.sample_identity());
}
template <class Message>
Guid Writer<Message>::guid() const {
  return endpoint_ ? detail::guid_of(endpoint_->writer->guid()) : Guid{};
}
template <class Message>
bool Writer<Message>::wait_for_reader(const Guid& reader, std::chrono::milliseconds timeout) const {
  if (!endpoint_) return false;
  const auto g = detail::fastdds_guid(reader);
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!endpoint_->writer_listener->has(g)) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}
template <class Message>
Guid Reader<Message>::guid() const {
  return endpoint_ ? detail::guid_of(endpoint_->reader->guid()) : Guid{};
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
bool Writer<Message>::wait_for_acknowledgments(std::chrono::milliseconds timeout) const {
  if (!endpoint_) return false;
  const auto ms = timeout.count();
  const eprosima::fastrtps::Duration_t wait(static_cast<std::int32_t>(ms / 1000), static_cast<std::uint32_t>(ms % 1000) * 1'000'000u);
  return endpoint_->writer->wait_for_acknowledgments(wait) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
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

template <class Message>
void to_cdr(const Message& message, std::vector<std::byte>& out) {
  typename PubSubTypeOf<Message>::type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<Message*>(&message))());
  if (!type.serialize(const_cast<Message*>(&message), &payload))
    throw std::runtime_error(std::string("CDR: cannot serialize a ") + type.getName());
  const auto* b = reinterpret_cast<const std::byte*>(payload.data);
  out.assign(b, b + payload.length);
}

template <class Message>
bool from_cdr(std::span<const std::byte> bytes, Message& out) {
  typename PubSubTypeOf<Message>::type type;
  if (bytes.empty()) return false;  // not even an encapsulation header
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &out);
  } catch (const std::exception&) {  // Fast CDR throws on a buffer that ends early
    return false;
  }
}

#define NDTLOC_INSTANTIATE(T, ros)                                                          \
  template std::size_t serialized_size<T>(const T&);                                        \
  template void to_cdr<T>(const T&, std::vector<std::byte>&);                               \
  template bool from_cdr<T>(std::span<const std::byte>, T&);                                \
  template class Writer<T>;                                                                 \
  template class Reader<T>;                                                                 \
  template Writer<T> Participant::writer<T>(std::string_view, const Qos&);                  \
  template Reader<T> Participant::reader<T>(std::string_view, const Qos&, Reader<T>::Callback);
NDTLOC_TOPIC_MESSAGES(NDTLOC_INSTANTIATE)
#undef NDTLOC_INSTANTIATE

}  // namespace ndtloc::transport
