// The Velodyne models: names, product ids, lasers and resolution, firing times and the built-in
// calibrations (vertical angles from the manuals).
#include <array>
#include <cmath>

#include "ndtloc/drivers/velodyne.hpp"
#include "velodyne_models.hpp"

namespace ndtloc::drivers {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Vertical angles (degrees) in packet order, from the manuals.
constexpr std::array<double, 16> kVlp16Vertical = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
constexpr std::array<double, 16> kVlp16HiResVertical = {-10.00, 0.67, -8.67, 2.00, -7.33, 3.33, -6.00, 4.67,
                                                        -4.67,  6.00, -3.33, 7.33, -2.00, 8.67, -0.67, 10.00};
constexpr std::array<double, 32> kHdl32Vertical = {
    -30.67, -9.33, -29.33, -8.00,  -28.00, -6.67, -26.67, -5.33, -25.33, -4.00,  -24.00,
    -2.67,  -22.67, -1.33, -21.33, 0.00,   -20.00, 1.33,  -18.67, 2.67,  -17.33, 4.00,
    -16.00, 5.33,  -14.67, 6.67,  -13.33, 8.00,  -12.00, 9.33,  -10.67, 10.67};
constexpr std::array<double, 32> kVlp32cVertical = {
    -25,    -1,     -1.667, -15.639, -11.31, 0,      -0.667, -8.843, -7.254, 0.333,  -0.333,
    -6.148, -5.333, 1.333,  0.667,   -4,     -4.667, 1.667,  1,      -3.667, -3.333, 3.333,
    2.333,  -2.667, -3,     7,       4.667,  -2.333, -2,     15,     10.333, -1.333};
constexpr std::array<double, 32> kVlp32cRotation = {
    -1.4, 4.2, -1.4, 1.4, -1.4, 1.4, -4.2, 1.4, -1.4, 4.2, -1.4, 1.4, -4.2, 1.4, -4.2, 1.4,
    -1.4, 4.2, -1.4, 4.2, -4.2, 1.4, -1.4, 1.4, -1.4, 1.4, -1.4, 4.2, -4.2, 1.4, -1.4, 1.4};

}  // namespace

VelodyneModelInfo velodyne_model_info(VelodyneModel m) {
  switch (m) {
    case VelodyneModel::VLP16:
    case VelodyneModel::VLP16HiRes: return {16, 0.002};
    case VelodyneModel::VLP32C: return {32, 0.004};
    case VelodyneModel::HDL32E: return {32, 0.002};
    case VelodyneModel::HDL64E_S2:
    case VelodyneModel::HDL64E_S3: return {64, 0.002};
    case VelodyneModel::VLS128: return {128, 0.004};
  }
  return {0, 0};
}

double velodyne_firing_offset_us(VelodyneModel m, std::size_t group, std::size_t j, std::size_t laser) {
  switch (m) {
    case VelodyneModel::VLP16:
    case VelodyneModel::VLP16HiRes: {
      // Two firing sequences per block: channels 0-15 and 16-31.
      const std::size_t sequence = j / 16;
      return 55.296 * static_cast<double>(2 * group + sequence) + 2.304 * static_cast<double>(j % 16);
    }
    case VelodyneModel::VLP32C: return 55.296 * static_cast<double>(group) + 2.304 * static_cast<double>(j / 2);
    case VelodyneModel::HDL32E: return 46.080 * static_cast<double>(group) + 1.152 * static_cast<double>(j);
    case VelodyneModel::HDL64E_S3: {
      // Upper and lower blocks fire together, four lasers at a time.
      constexpr double within[4] = {0.0, 1.3, 2.5, 3.7};
      return 57.6 * static_cast<double>(group) + 7.2 * static_cast<double>(j / 4) + within[j % 4];
    }
    case VelodyneModel::HDL64E_S2: {
      constexpr double within[4] = {0.0, 1.26, 2.46, 3.66};
      return 48.0 * static_cast<double>(group) + 6.0 * static_cast<double>(j / 4) + within[j % 4];
    }
    case VelodyneModel::VLS128:
      return 53.3 * static_cast<double>(group) + 2.665 * static_cast<double>(laser / 8 + laser / 64) - 8.7;
  }
  return 0;
}

std::string_view to_string(VelodyneModel model) {
  switch (model) {
    case VelodyneModel::VLP16: return "vlp16";
    case VelodyneModel::VLP16HiRes: return "vlp16hires";
    case VelodyneModel::VLP32C: return "vlp32c";
    case VelodyneModel::HDL32E: return "hdl32e";
    case VelodyneModel::HDL64E_S2: return "hdl64e_s2";
    case VelodyneModel::HDL64E_S3: return "hdl64e_s3";
    case VelodyneModel::VLS128: return "vls128";
  }
  return "?";
}

std::optional<VelodyneModel> parse_velodyne_model(std::string_view name) {
  for (auto m : {VelodyneModel::VLP16, VelodyneModel::VLP16HiRes, VelodyneModel::VLP32C, VelodyneModel::HDL32E,
                 VelodyneModel::HDL64E_S2, VelodyneModel::HDL64E_S3, VelodyneModel::VLS128})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

std::optional<VelodyneModel> velodyne_model_from_product_id(std::uint8_t id) {
  switch (id) {
    case 0x21: return VelodyneModel::HDL32E;
    case 0x22: return VelodyneModel::VLP16;
    case 0x24: return VelodyneModel::VLP16HiRes;
    case 0x28: return VelodyneModel::VLP32C;
    case 0xA1: case 0x63: return VelodyneModel::VLS128;
  }
  return std::nullopt;
}

double velodyne_distance_resolution(VelodyneModel model) { return velodyne_model_info(model).resolution; }

double velodyne_laser_delay_us(VelodyneModel model, std::size_t laser) {
  // Channel laser % 32 (32 a block) of the first firing group; banks that fire together share it.
  return velodyne_firing_offset_us(model, 0, laser % 32, laser) - velodyne_firing_offset_us(model, 0, 0, 0);
}

double velodyne_firing_period_us(VelodyneModel model) {
  // VLP-16 holds two firing sequences a block: the second starts at channel 16.
  if (model == VelodyneModel::VLP16 || model == VelodyneModel::VLP16HiRes)
    return velodyne_firing_offset_us(model, 0, 16, 0) - velodyne_firing_offset_us(model, 0, 0, 0);
  return velodyne_firing_offset_us(model, 1, 0, 0) - velodyne_firing_offset_us(model, 0, 0, 0);
}

std::optional<VelodyneCalibration> default_velodyne_calibration(VelodyneModel model) {
  VelodyneCalibration c;
  c.distance_resolution = velodyne_model_info(model).resolution;
  auto fill = [&](const auto& vertical, const double* rotation) {
    for (std::size_t i = 0; i < vertical.size(); ++i) {
      VelodyneLaser l;
      l.vertical = vertical[i] * kDeg;
      l.rotation = rotation ? rotation[i] * kDeg : 0.0;
      c.lasers.push_back(l);
    }
  };
  switch (model) {
    case VelodyneModel::VLP16: fill(kVlp16Vertical, nullptr); break;
    case VelodyneModel::VLP16HiRes: fill(kVlp16HiResVertical, nullptr); break;
    case VelodyneModel::HDL32E: fill(kHdl32Vertical, nullptr); break;
    case VelodyneModel::VLP32C: fill(kVlp32cVertical, kVlp32cRotation.data()); break;
    case VelodyneModel::HDL64E_S2:
    case VelodyneModel::HDL64E_S3:
    case VelodyneModel::VLS128: return std::nullopt;
  }
  c.finalize();
  return c;
}

std::optional<VelodyneModel> velodyne_model_for(std::string_view sensor, std::uint8_t product_id) {
  return sensor == "auto" ? velodyne_model_from_product_id(product_id) : parse_velodyne_model(sensor);
}

}  // namespace ndtloc::drivers
