// The state behind a Participant: the Fast DDS participant, its topics (shared by the endpoints of
// this process), what discovery has seen, and the ros_discovery_info announcement that makes `ros2
// node list` show us. Internal to transport/.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "ndtloc/transport/participant.hpp"

namespace ndtloc::transport::detail {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;  // GUIDs, discovery info, memory policies

Guid guid_of(const rtps::GUID_t& guid);
rtps::GUID_t fastdds_guid(const Guid& guid);
// What discovery has told us about one remote or local endpoint.
struct SeenEndpoint {
  std::string topic, type, type_hash;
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
  std::vector<Guid> readers, writers;  // ours, for ros_discovery_info
  dds::DataWriter* discovery_writer = nullptr;

  ~Domain() override;
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override;
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override;
  // A remote or local writer or reader that discovery reported, or reported gone.
  template <class Proxy>
  void note_endpoint(const Proxy& proxy, bool removed, bool writer);

  // A topic of this name and type, made on first use (caller holds the mutex).
  dds::Topic* acquire_topic(const std::string& name, dds::TypeSupport type);
  void release_topic(dds::Topic* topic);
  // ros_discovery_info: this participant's one node and its endpoints, laid out for the options'
  // ros_distro (caller holds the mutex).
  void announce_node();
};

}  // namespace ndtloc::transport::detail
