// Ouster lidar packets (firmware 2.x/3.x, UDP 7502): the LEGACY, RNG19_RFL8_SIG16_NIR16,
// RNG19_RFL8_SIG16_NIR16_DUAL and RNG15_RFL8_NIR8 profiles, assembled into organized frames
// (H rows x W columns, staggered: column = measurement id), with the xyz look-up table of the SDK.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ndtloc::drivers {

enum class OusterProfile { Legacy, Rng19Rfl8Sig16Nir16, Rng19Rfl8Sig16Nir16Dual, Rng15Rfl8Nir8 };
std::optional<OusterProfile> parse_ouster_profile(std::string_view name);
std::string_view to_string(OusterProfile profile);

struct OusterMetadata {
  std::string prod_line;
  std::string firmware;                // build_rev / image_rev, e.g. "v2.3.0"
  OusterProfile profile = OusterProfile::Legacy;
  std::string unsupported_profile;     // a lidar profile we cannot decode (its packets are refused)
  std::uint16_t udp_port_lidar = 7502, udp_port_imu = 7503;
  bool crc = false;                    // firmware 3.x and later end lidar packets with a CRC-64
  std::size_t pixels_per_column = 0;   // H
  std::size_t columns_per_packet = 0;
  std::size_t columns_per_frame = 0;   // W
  std::array<std::size_t, 2> column_window{0, 0};
  int frame_rate_hz = 10;              // from lidar_mode "WxR" (10 when absent)
  std::vector<int> pixel_shift_by_row;
  std::vector<double> beam_altitude_angles, beam_azimuth_angles;  // degrees
  std::array<double, 16> beam_to_lidar{};    // row-major, mm
  std::array<double, 16> lidar_to_sensor{};  // row-major, mm

  std::size_t packet_size() const;  // bytes of one lidar packet for this profile and layout
  // Column of staggered pixel (row u, column v) in the destaggered image, where each column is one
  // direction of view: (v + pixel_shift_by_row[u]) mod W, the SDK's destagger.
  std::size_t destaggered_column(std::size_t u, std::size_t v) const;
};

// Reads the sensor metadata JSON, flat (legacy) or nested form. Throws std::runtime_error naming the
// file and the missing or malformed key.
OusterMetadata read_ouster_metadata(const std::string& path);
OusterMetadata parse_ouster_metadata(std::string_view json, std::string_view name);

// One frame, staggered: pixel (row u, column v) at u * W + v. Columns that never arrived stay zero.
struct OusterFrame {
  std::uint16_t frame_id = 0;
  std::size_t width = 0, height = 0;
  std::vector<std::uint64_t> timestamp;      // [W], ns
  std::vector<std::uint16_t> measurement_id;  // [W]
  std::vector<std::uint64_t> status;         // [W]
  std::vector<std::uint32_t> range, range2;  // [H*W], mm (range2: second return, dual profile)
  std::vector<std::uint8_t> reflectivity, reflectivity2;
  std::vector<std::uint16_t> signal, signal2, near_ir;
  std::size_t columns_received = 0;
};

enum class OusterPacketError { kNone, kWrongSize, kBadPacketType, kBadMeasurementId, kCrcMismatch, kUnsupportedProfile };
std::string_view to_string(OusterPacketError e);

class OusterDecoder {
 public:
  explicit OusterDecoder(OusterMetadata metadata);
  const OusterMetadata& metadata() const { return meta_; }

  // Adds a lidar packet; a frame completed by it (the frame id changed) is moved into `done`.
  OusterPacketError add(std::span<const std::byte> packet, std::vector<OusterFrame>& done);
  // The frame in progress, if any.
  std::optional<OusterFrame> flush();
  // Gives a frame's memory back for the frames to come (optional; without it every frame allocates).
  void recycle(OusterFrame&& frame);

  // Sensor-frame points (metres) of pixel (u, v) at range r (mm): the SDK's xyz formula.
  std::array<double, 3> xyz(std::size_t u, std::size_t v, std::uint32_t range_mm) const;

  // The ray pixel (u, v) measures along, in the sensor frame: the point at range r (mm) is
  // origin + (r - range_offset_mm) / 1000 * direction (metres; direction of unit length).
  struct Beam {
    std::array<double, 3> origin, direction;
    double range_offset_mm;
  };
  Beam beam(std::size_t u, std::size_t v) const;

 private:
  void start_frame(std::uint16_t id);
  void finish(OusterFrame& f);  // column-major assembly buffers -> row-major images
  OusterMetadata meta_;
  std::vector<OusterFrame> spare_;
  std::vector<bool> arrived_;  // columns of the frame in progress that came
  std::vector<std::uint32_t> scratch32_;
  std::vector<std::uint16_t> scratch16_;
  std::vector<std::uint8_t> scratch8_;
  std::optional<OusterFrame> current_;
  std::vector<std::array<double, 3>> direction_, offset_;  // per pixel, mm, lidar frame
};

// CRC-64/ECMA-182 with all-ones init and xorout (Ouster firmware 3.x packet footers).
std::uint64_t crc64_ouster(std::span<const std::byte> data);

// LEGACY IMU packet (UDP 7503, 48 bytes).
struct OusterImu {
  std::uint64_t sys_ts = 0, accel_ts = 0, gyro_ts = 0;  // ns
  std::array<float, 3> acceleration{};                  // g
  std::array<float, 3> angular_velocity{};              // degrees per second
};
std::optional<OusterImu> decode_ouster_imu(std::span<const std::byte> packet);

// The nested (SDK 0.x) metadata JSON of `metadata`; parse_ouster_metadata reads it back equal.
std::string ouster_metadata_json(const OusterMetadata& metadata);

}  // namespace ndtloc::drivers
