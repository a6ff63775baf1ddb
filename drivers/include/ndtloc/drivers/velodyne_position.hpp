// Velodyne position packets (UDP 8308, 512 bytes): the sensor's clock, PPS state and the NMEA sentence
// it received from the GPS.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace ndtloc::drivers {

enum class PpsStatus : std::uint8_t { None = 0, Synchronizing = 1, Locked = 2, Error = 3 };

// A position from $GPRMC or $GPGGA.
struct GnssFix {
  bool valid = false;             // RMC status 'A', or GGA quality > 0
  double latitude = 0;            // degrees, north positive
  double longitude = 0;           // degrees, east positive
  double utc_seconds_of_day = 0;
  double speed_knots = 0;         // RMC only
  double course_degrees = 0;      // RMC only
};

struct VelodynePosition {
  std::uint32_t top_of_hour_us = 0;
  PpsStatus pps = PpsStatus::None;
  std::string nmea;               // without CR/LF and padding
  std::optional<GnssFix> fix;     // when the sentence parses and its checksum holds
};

// nullopt for a payload that is not 512 bytes.
std::optional<VelodynePosition> decode_velodyne_position(std::span<const std::byte> payload);

// Parses $GPRMC / $GPGGA (and the GN/GL talkers); nullopt for other sentences, a bad checksum or
// malformed fields.
std::optional<GnssFix> parse_nmea(const std::string& sentence);

}  // namespace ndtloc::drivers
