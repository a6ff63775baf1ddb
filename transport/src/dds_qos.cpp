#include "dds_qos.hpp"

#include <memory>
#include <stdexcept>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

namespace ndtloc::transport::detail {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;       // memory policies, octets
namespace transports = eprosima::fastdds::rtps;  // transport descriptors
using eprosima::fastrtps::types::ReturnCode_t;

dds::DomainParticipantQos participant_qos(const ParticipantOptions& o) {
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
  // The built-in transports (UDPv4 and shared memory) unless something of them is asked for.
  if (o.transport != TransportMode::Default || o.localhost_only || o.socket_buffer_bytes || o.shm_segment_bytes) {
    qos.transport().use_builtin_transports = false;
    if (o.transport != TransportMode::SharedMemory) {
      auto udp = std::make_shared<transports::UDPv4TransportDescriptor>();
      if (o.localhost_only) udp->interfaceWhiteList.emplace_back("127.0.0.1");
      udp->sendBufferSize = udp->receiveBufferSize = o.socket_buffer_bytes;
      qos.transport().user_transports.push_back(udp);
    }
    if (o.transport != TransportMode::Udp) {
      auto shm = std::make_shared<transports::SharedMemTransportDescriptor>();
      if (o.shm_segment_bytes) shm->segment_size(o.shm_segment_bytes);
      qos.transport().user_transports.push_back(shm);
    }
  }
  if (!o.security_enclave.empty()) add_security(qos, o.security_enclave);
  return qos;
}

namespace {

// The ROS 2 profile onto a Fast DDS writer or reader QoS (both have the same policies).
template <class EndpointQos>
EndpointQos endpoint_qos(EndpointQos e, const Qos& q, const std::string& user_data) {
  e.reliability().kind =
      q.reliability == Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  e.durability().kind =
      q.durability == Durability::TransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  e.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  e.history().depth = q.depth;
  // As rmw_fastrtps: messages of any size (the preallocated mode refuses a big PointCloud2).
  e.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  e.data_sharing().off();
  if (!user_data.empty()) e.user_data().data_vec(std::vector<rtps::octet>(user_data.begin(), user_data.end()));
  return e;
}

}  // namespace

dds::DataWriterQos writer_qos(const Qos& q, const std::string& user_data) {
  dds::DataWriterQos w = endpoint_qos(dds::DATAWRITER_QOS_DEFAULT, q, user_data);
  // A reliable writer whose readers fall behind waits at most this long, then drops the oldest.
  w.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100'000'000);
  return w;
}

dds::DataReaderQos reader_qos(const Qos& q, const std::string& user_data) {
  return endpoint_qos(dds::DATAREADER_QOS_DEFAULT, q, user_data);
}

}  // namespace ndtloc::transport::detail
