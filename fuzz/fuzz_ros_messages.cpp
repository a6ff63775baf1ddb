// Recorded message blobs (ROS 1 serialization and CDR, as bags and MCAP hold them) of every type the
// recordings carry: decoded, transcoded to the other encoding, a PointCloud2's layout unpacked and a
// LaserScan's readings turned into points.
// The first byte picks the type and the encoding.
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "ndtloc/core/laser_scan.hpp"
#include "ndtloc/core/packed_cloud.hpp"
#include "ndtloc/io/ros_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace ndtloc::io;
  const auto type = static_cast<msg::Type>(1 + data[0] % 10);  // PointCloud2 .. LaserScan
  const MessageEncoding from = (data[0] / 10) % 2 ? MessageEncoding::Cdr : MessageEncoding::Ros1;
  const MessageEncoding to = from == MessageEncoding::Cdr ? MessageEncoding::Ros1 : MessageEncoding::Cdr;
  const auto blob = ndtloc::fuzz::bytes(data + 1, size - 1);
  std::vector<std::byte> out;
  ndtloc::fuzz::refuses_or_reads([&] { msg::transcode(type, blob, from, to, out); });
  if (type == msg::Type::LaserScan)
    ndtloc::fuzz::refuses_or_reads([&] {
      std::vector<Eigen::Vector2f> points;
      try {
        (void)ndtloc::laser_scan_points(msg::decode_as<msg::LaserScan>(blob, from).scan, points);
      } catch (const std::invalid_argument&) {  // a malformed layout, refused with the reason
      }
    });
  if (type == msg::Type::PointCloud2)
    ndtloc::fuzz::refuses_or_reads([&] {
      const auto m = msg::decode_as<msg::PointCloud2>(blob, from);
      std::string error;
      (void)ndtloc::unpack_cloud(m.layout, error);
    });
  return 0;
}
