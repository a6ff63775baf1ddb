// Velodyne data packets (UDP 2368, 1206 bytes): VLP-16 (and Puck LITE / Hi-Res), VLP-32C, HDL-32E,
// HDL-64E S2/S3, VLS-128; single and dual return. Decoding is a pure function of the bytes and the calibration, with
// one piece of state: the rotation rate of the previous packet, for packets that cannot tell their own.
// Layouts and formulas: docs/packet-formats (Velodyne manuals, ros-drivers/velodyne).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ndtloc/drivers/lidar_point.hpp"

namespace ndtloc::drivers {

enum class VelodyneModel { VLP16, VLP16HiRes, VLP32C, HDL32E, HDL64E_S2, HDL64E_S3, VLS128 };
std::string_view to_string(VelodyneModel model);          // "vlp16", "vlp32c", "hdl64e_s3", ...
std::optional<VelodyneModel> parse_velodyne_model(std::string_view name);
// From the product byte (offset 1205); nullopt for ids we do not decode.
std::optional<VelodyneModel> velodyne_model_from_product_id(std::uint8_t id);

struct VelodyneLaser {
  double vertical = 0;            // radians
  double rotation = 0;            // radians, subtracted from the azimuth
  double distance_offset = 0;     // metres, added to the measured distance
  double vertical_offset = 0;     // metres
  double horizontal_offset = 0;   // metres
  // HDL-64E: two-point distance corrections (metres) and the intensity model.
  double distance_offset_x = 0, distance_offset_y = 0;
  bool two_point = false;         // distance_offset_x/y given
  double focal_distance = 0, focal_slope = 0;
  double min_intensity = 0, max_intensity = 255;
  // Precomputed.
  double cos_vertical = 1, sin_vertical = 0;
  double cos_rotation = 1, sin_rotation = 0;
  std::uint16_t ring = 0;
};

struct VelodyneCalibration {
  std::vector<VelodyneLaser> lasers;  // in packet (channel) order
  double distance_resolution = 0.002; // metres per count
  void finalize();                    // fills the precomputed terms and the rings (by elevation)
};

// Metres per distance count: 2 mm (VLP-16, HDL-32E), 4 mm (VLP-32C, VLS-128).
double velodyne_distance_resolution(VelodyneModel model);

// The manuals' firing timing, as the decoder uses it: when a laser fires after its firing sequence
// starts (µs), and the time between two firings of the same laser (µs).
double velodyne_laser_delay_us(VelodyneModel model, std::size_t laser);
double velodyne_firing_period_us(VelodyneModel model);

// Built-in calibration for the models whose angles are fixed (VLP-16, VLP-16 Hi-Res, VLP-32C,
// HDL-32E); nullopt for HDL-64E and VLS-128, which need their files.
std::optional<VelodyneCalibration> default_velodyne_calibration(VelodyneModel model);

// The YAML of the ROS velodyne driver and nebula (`lasers: [{laser_id, vert_correction, rot_correction,
// dist_correction, vert_offset_correction, horiz_offset_correction, ...}]`, radians and metres), or
// VeloView's XML. Throws std::runtime_error naming the file and what was wrong.
VelodyneCalibration read_velodyne_calibration(const std::string& path, VelodyneModel model);

// What a decoder of a stream is set up with: the model named by `sensor` ("vlp16", ...) or, for
// "auto", the one the packet's product id says (nullopt when neither is a model we decode); the
// calibration file's when given, else the built-in one (std::runtime_error when there is none).
std::optional<VelodyneModel> velodyne_model_for(std::string_view sensor, std::uint8_t product_id);
VelodyneCalibration velodyne_calibration_for(VelodyneModel model, const std::string& path);

enum class ReturnSelection { Strongest, Last, Dual };
std::optional<ReturnSelection> parse_return_selection(std::string_view s);  // "strongest", "last", "dual"

struct VelodynePacketInfo {
  std::uint32_t top_of_hour_us = 0;
  std::uint8_t return_mode = 0;   // 0x37 strongest, 0x38 last, 0x39 dual
  std::uint8_t product_id = 0;
};

// Why a packet was skipped; kNone when it decoded.
enum class PacketError { kNone, kWrongSize, kBadBlockFlag, kAzimuthOutOfRange, kUnknownModel };
std::string_view to_string(PacketError e);

// How a point's azimuth is found between the block azimuths the packet carries.
enum class AzimuthModel {
  PerFiring,  // each firing at its own time along the packet's rotation rate (the sensor's truth)
  // nebula's conventions, only to reproduce its reference clouds: VLP-16 interpolates towards the next
  // block but not in the last block (nor in the strongest blocks of dual mode, which take the next
  // pair's azimuth), VLP-32C steps every channel by 2.304 µs, VLS-128 interpolates the 4th bank only; the
  // corrected angle (azimuth - laser rotation) rounded to 0.01 degree.
  Nebula,
};

class VelodyneDecoder {
 public:
  VelodyneDecoder(VelodyneModel model, VelodyneCalibration calibration, ReturnSelection returns,
                  AzimuthModel azimuth = AzimuthModel::PerFiring);

  VelodyneModel model() const { return model_; }
  // Appends the packet's points (firing order) to `out`; `hour_base` is the start of the hour the
  // packet's timestamp counts from, in seconds. Nothing is appended for a packet that fails.
  PacketError decode(std::span<const std::byte> payload, double hour_base, std::vector<LidarPoint>& out);

  static std::optional<VelodynePacketInfo> info(std::span<const std::byte> payload);

  // The return mode of the last packet decoded: "dual", "last", "strongest", or "single" for the
  // HDL-64E, whose packets say only whether they are dual.
  std::string_view return_mode() const { return return_mode_; }

 private:
  struct NebulaAngles {
    double azimuth;    // what nebula reports as the point's azimuth, degrees
    double corrected;  // azimuth minus the laser's rotation correction, rounded as nebula does
  };
  NebulaAngles nebula_azimuth(double base, double diff, double block_azimuth, std::size_t j, std::size_t laser,
                              double rotation) const;

  static constexpr std::size_t kFiringGroups = 13, kBanks = 4, kChannels = 32;
  // The calibration by 32-laser bank and channel, in float columns for the vectorised geometry;
  // lasers without HDL-64E corrections have zero two-point terms and focal slope.
  struct LaserSlots {
    static constexpr std::size_t kSlots = kBanks * kChannels;
    std::array<float, kSlots> cos_vertical{}, sin_vertical{}, cos_rotation{}, sin_rotation{};
    std::array<float, kSlots> vertical_offset{}, horizontal_offset{};
    std::array<double, kSlots> distance_offset{};
    std::array<float, kSlots> two_point_slope_x{}, two_point_slope_y{}, two_point_offset_x{}, two_point_offset_y{};
    std::array<float, kSlots> focal_offset{}, focal_slope{}, min_intensity{}, max_intensity{};
    std::array<float, kSlots> firing_delay{};  // µs after the firing group's first firing
    std::array<std::uint16_t, kSlots> laser{}, ring{};
    LaserSlots() { max_intensity.fill(255.0f); }
  };
  // One block's firings: alpha = azimuth - laser rotation, and the azimuth (degrees, < 360 + 1).
  struct BlockAngles {
    std::array<float, kChannels> cos_alpha, sin_alpha, azimuth;
  };
  void firing_angles(std::uint16_t hundredths, std::size_t bank, double rate, BlockAngles& out) const;
  template <bool kHdl64>
  void decode_block(const std::byte* block, std::size_t bank, const std::byte* partner, std::uint8_t echo,
                    const BlockAngles& angles, const double* firing, double packet_time,
                    std::vector<LidarPoint>& out) const;
  // Firing time (µs after the packet's timestamp) by firing group, 32-laser bank and channel.
  double firing_us(std::size_t group, std::size_t bank, std::size_t j) const {
    return firing_us_[(group * kBanks + bank) * kChannels + j];
  }

  VelodyneModel model_;
  VelodyneCalibration calibration_;
  std::array<double, kFiringGroups * kBanks * kChannels> firing_us_{};
  LaserSlots slots_;
  bool corrections_ = false;  // some laser has HDL-64E two-point or focal corrections
  ReturnSelection returns_;
  AzimuthModel azimuth_model_;
  std::string_view return_mode_ = "strongest";
  double rate_ = 0;  // degrees per microsecond, from the last packet that could tell
};

// Start of the hour that a packet's top-of-hour microseconds belong to, given a wall-clock time near
// it (the capture time, seconds): handles packets stamped just before or after the hour turned.
double velodyne_hour_base(double wall_time, std::uint32_t top_of_hour_us);

}  // namespace ndtloc::drivers
