// A DDS type whose samples are CDR bytes made elsewhere (std::vector<std::byte>, encapsulation
// header included), under any type name: ros_discovery_info, whose layout depends on the ROS 2
// distribution (ros_graph.hpp), is written through it. Internal to transport/.
#pragma once

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace ndtloc::transport::detail {

class RawCdrType : public eprosima::fastdds::dds::TopicDataType {
 public:
  using Bytes = std::vector<std::byte>;
  RawCdrType(const std::string& dds_type_name, std::uint32_t max_bytes) {
    setName(dds_type_name.c_str());
    m_typeSize = max_bytes;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const Bytes& b = *static_cast<const Bytes*>(data);
    if (b.size() < 4 || b.size() > payload->max_size) return false;
    std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<std::uint32_t>(b.size());
    payload->encapsulation = static_cast<std::uint16_t>(b[1]) == 1 ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    auto& b = *static_cast<Bytes*>(data);
    const auto* p = reinterpret_cast<const std::byte*>(payload->data);
    b.assign(p, p + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<const Bytes*>(data)->size()); };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* data) override { delete static_cast<Bytes*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

}  // namespace ndtloc::transport::detail
