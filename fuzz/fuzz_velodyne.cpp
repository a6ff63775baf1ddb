// Velodyne data and position packets: the first byte picks the model and the return selection, the
// rest is the packet. HDL-64E and VLS-128 (which need calibration files) get a made-up one.
#include <vector>

#include "fuzz_support.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/drivers/velodyne_position.hpp"

namespace {

using namespace ndtloc::drivers;

VelodyneCalibration calibration_for(VelodyneModel model) {
  if (auto c = default_velodyne_calibration(model)) return *c;
  VelodyneCalibration c;
  const std::size_t lasers = model == VelodyneModel::VLS128 ? 128 : 64;
  for (std::size_t i = 0; i < lasers; ++i) {
    VelodyneLaser l;
    l.vertical = (-25.0 + 40.0 * static_cast<double>(i) / static_cast<double>(lasers)) * 3.14159265358979 / 180;
    l.rotation = (static_cast<double>(i % 4) - 1.5) * 0.01;
    l.distance_offset = 0.01 * static_cast<double>(i % 3);
    c.lasers.push_back(l);
  }
  c.distance_resolution = velodyne_distance_resolution(model);
  c.finalize();
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static constexpr VelodyneModel kModels[] = {VelodyneModel::VLP16,     VelodyneModel::VLP16HiRes, VelodyneModel::VLP32C,
                                       VelodyneModel::HDL32E,    VelodyneModel::HDL64E_S2,  VelodyneModel::HDL64E_S3,
                                       VelodyneModel::VLS128};
  const ReturnSelection returns = static_cast<ReturnSelection>((data[0] / 7) % 3);
  const AzimuthModel azimuth = (data[0] / 21) % 2 ? AzimuthModel::Nebula : AzimuthModel::PerFiring;
  static std::vector<std::vector<VelodyneDecoder>> decoders = [] {
    std::vector<std::vector<VelodyneDecoder>> d;
    for (VelodyneModel m : kModels) {
      d.emplace_back();
      for (int r = 0; r < 3; ++r)
        for (int a = 0; a < 2; ++a)
          d.back().emplace_back(m, calibration_for(m), static_cast<ReturnSelection>(r), a ? AzimuthModel::Nebula : AzimuthModel::PerFiring);
    }
    return d;
  }();
  const auto packet = ndtloc::fuzz::bytes(data + 1, size - 1);
  std::vector<LidarPoint> points;
  ndtloc::fuzz::refuses_or_reads([&] {
    (void)VelodyneDecoder::info(packet);
    (void)decoders[data[0] % 7][static_cast<std::size_t>(returns) * 2 + (azimuth == AzimuthModel::Nebula)].decode(packet, 0, points);
    (void)decode_velodyne_position(packet);
  });
  return 0;
}
