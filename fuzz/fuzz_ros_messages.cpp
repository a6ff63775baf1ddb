// Recorded message blobs (ROS 1 serialization and CDR, as bags and MCAP hold them) of every type the
// recordings carry: decoded, transcoded to the other encoding, and a PointCloud2's layout unpacked.
// The first byte picks the type and the encoding.
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "ndtloc/core/packed_cloud.hpp"
#include "ndtloc/io/ros_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace ndtloc::io;
  const auto type = static_cast<msg::Type>(1 + data[0] % 9);  // PointCloud2 .. OusterPacket
  const MessageEncoding from = (data[0] / 9) % 2 ? MessageEncoding::Cdr : MessageEncoding::Ros1;
  const MessageEncoding to = from == MessageEncoding::Cdr ? MessageEncoding::Ros1 : MessageEncoding::Cdr;
  const auto blob = ndtloc::fuzz::bytes(data + 1, size - 1);
  std::vector<std::byte> out;
  ndtloc::fuzz::refuses_or_reads([&] { msg::transcode(type, blob, from, to, out); });
  if (type == msg::Type::PointCloud2)
    ndtloc::fuzz::refuses_or_reads([&] {
      const auto m = msg::decode_as<msg::PointCloud2>(blob, from);
      std::string error;
      (void)ndtloc::unpack_cloud(m.layout, error);
    });
  return 0;
}
