// Every DDS message type's CDR as a reader takes it off the wire (transport::from_cdr, the generated
// types' deserialization), a PointCloud2's conversion to a cloud and a LaserScan's to points: the first
// byte picks the type.
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/laser_scan.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace {

using Decode = void (*)(std::span<const std::byte>);

template <class M>
void decode(std::span<const std::byte> cdr) {
  M m;
  if (!ndtloc::transport::from_cdr(cdr, m)) return;
  if constexpr (std::is_same_v<M, sensor_msgs::msg::PointCloud2>) {
    std::string error;
    (void)ndtloc::transport::to_point_cloud(m, error);
  }
  if constexpr (std::is_same_v<M, sensor_msgs::msg::LaserScan>) {
    std::vector<Eigen::Vector2f> points;
    try {
      (void)ndtloc::laser_scan_points(ndtloc::transport::to_laser_scan(m), points);
    } catch (const std::invalid_argument&) {  // a malformed layout, refused with the reason
    }
  }
}

#define NDTLOC_DECODER(T, ros) &decode<T>,
constexpr Decode kDecoders[] = {NDTLOC_TOPIC_MESSAGES(NDTLOC_DECODER)};
#undef NDTLOC_DECODER

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  constexpr std::size_t n = sizeof kDecoders / sizeof kDecoders[0];
  ndtloc::fuzz::refuses_or_reads([&] { kDecoders[data[0] % n](ndtloc::fuzz::bytes(data + 1, size - 1)); });
  return 0;
}
