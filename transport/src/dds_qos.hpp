// Fast DDS QoS from ours: the participant's (its profiles file, transports, the ROS 2 enclave user
// data, DDS Security) and each endpoint's (the ROS 2 profile of qos.hpp). Internal to transport/.
#pragma once

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/qos.hpp"

namespace ndtloc::transport::detail {

// Throws std::runtime_error for a profiles file or profile that does not load, or an enclave that
// lacks a file.
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const ParticipantOptions& o);
// user_data: what the endpoint announces in USER_DATA (a ROS 2 type hash, ros_graph.hpp).
eprosima::fastdds::dds::DataWriterQos writer_qos(const Qos& q, const std::string& user_data = {});
eprosima::fastdds::dds::DataReaderQos reader_qos(const Qos& q, const std::string& user_data = {});
// DDS Security's builtin plugins with an sros2 enclave's files.
void add_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& enclave);

}  // namespace ndtloc::transport::detail
