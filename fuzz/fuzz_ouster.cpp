// Ouster lidar and IMU packets against each profile's metadata (OS1-64 at 1024 columns; the legacy
// profile, the RNG19 single and dual, the low-data RNG15; with and without a CRC footer), and the
// metadata JSON itself: the first byte picks which.
#include <optional>
#include <vector>

#include "fuzz_support.hpp"
#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/sim/ouster_encoder.hpp"

namespace {

using namespace ndtloc::drivers;

std::vector<OusterDecoder>& decoders() {
  static std::vector<OusterDecoder> d = [] {
    std::vector<OusterDecoder> out;
    for (OusterProfile p : {OusterProfile::Legacy, OusterProfile::Rng19Rfl8Sig16Nir16, OusterProfile::Rng19Rfl8Sig16Nir16Dual,
                            OusterProfile::Rng15Rfl8Nir8})
      for (bool crc : {false, true}) {
        OusterMetadata m = ndtloc::sim::simulated_ouster_metadata("os1-64", 1024, 10, p);
        m.crc = crc && p != OusterProfile::Legacy;
        out.emplace_back(m);
      }
    return out;
  }();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto rest = ndtloc::fuzz::bytes(data + 1, size - 1);
  if (data[0] >= 0xf0) {
    ndtloc::fuzz::refuses_or_reads([&] { (void)parse_ouster_metadata(ndtloc::fuzz::text(data + 1, size - 1), "fuzz.json"); });
    return 0;
  }
  auto& all = decoders();
  OusterDecoder& d = all[data[0] % all.size()];
  std::vector<OusterFrame> done;
  ndtloc::fuzz::refuses_or_reads([&] {
    (void)d.add(rest, done);
    (void)decode_ouster_imu(rest);
    if (data[0] & 0x80) (void)d.flush();
  });
  return 0;
}
