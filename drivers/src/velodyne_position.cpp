#include "ndtloc/drivers/velodyne_position.hpp"

#include <charconv>
#include <cstring>
#include <vector>

namespace ndtloc::drivers {
namespace {

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == sep) {
      out.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  return out;
}

std::optional<double> number(std::string_view s) {
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || p != s.data() + s.size()) return std::nullopt;
  return v;
}

// ddmm.mmmm (or dddmm.mmmm) and a hemisphere letter -> signed degrees.
std::optional<double> coordinate(std::string_view value, std::string_view hemisphere) {
  const auto v = number(value);
  if (!v || hemisphere.size() != 1) return std::nullopt;
  const double degrees = static_cast<int>(*v / 100.0);
  const double result = degrees + (*v - degrees * 100.0) / 60.0;
  const char h = hemisphere[0];
  if (h == 'S' || h == 'W') return -result;
  if (h == 'N' || h == 'E') return result;
  return std::nullopt;
}

std::optional<double> time_of_day(std::string_view hhmmss) {
  const auto v = number(hhmmss);
  if (!v || hhmmss.size() < 6) return std::nullopt;
  const int h = static_cast<int>(*v / 10000), m = static_cast<int>(*v / 100) % 100;
  return h * 3600.0 + m * 60.0 + (*v - h * 10000.0 - m * 100.0);
}

}  // namespace

std::optional<GnssFix> parse_nmea(const std::string& sentence) {
  // $<body>*HH with HH the XOR of the body's bytes.
  if (sentence.size() < 10 || sentence[0] != '$') return std::nullopt;
  const auto star = sentence.rfind('*');
  if (star == std::string::npos || star + 3 > sentence.size()) return std::nullopt;
  unsigned sum = 0;
  for (std::size_t i = 1; i < star; ++i) sum ^= static_cast<unsigned char>(sentence[i]);
  unsigned given = 0;
  const auto [p, ec] = std::from_chars(sentence.data() + star + 1, sentence.data() + star + 3, given, 16);
  if (ec != std::errc{} || given != sum) return std::nullopt;
  const auto f = split(std::string_view(sentence).substr(1, star - 1), ',');
  if (f.empty() || f[0].size() != 5) return std::nullopt;
  const std::string_view type = f[0].substr(2);
  GnssFix fix;
  if (type == "RMC" && f.size() >= 10) {
    const auto t = time_of_day(f[1]);
    const auto lat = coordinate(f[3], f[4]), lon = coordinate(f[5], f[6]);
    if (!t || !lat || !lon) return std::nullopt;
    fix.valid = f[2] == "A";
    fix.utc_seconds_of_day = *t, fix.latitude = *lat, fix.longitude = *lon;
    fix.speed_knots = number(f[7]).value_or(0);
    fix.course_degrees = number(f[8]).value_or(0);
    return fix;
  }
  if (type == "GGA" && f.size() >= 7) {
    const auto t = time_of_day(f[1]);
    const auto lat = coordinate(f[2], f[3]), lon = coordinate(f[4], f[5]);
    const auto quality = number(f[6]);
    if (!t || !lat || !lon || !quality) return std::nullopt;
    fix.valid = *quality > 0;
    fix.utc_seconds_of_day = *t, fix.latitude = *lat, fix.longitude = *lon;
    return fix;
  }
  return std::nullopt;
}

std::optional<VelodynePosition> decode_velodyne_position(std::span<const std::byte> payload) {
  if (payload.size() != 512) return std::nullopt;
  VelodynePosition pos;
  std::memcpy(&pos.top_of_hour_us, payload.data() + 198, 4);
  pos.pps = static_cast<PpsStatus>(std::to_integer<unsigned>(payload[202]) & 3);
  const char* text = reinterpret_cast<const char*>(payload.data() + 206);
  std::size_t n = 0;
  while (n < 512 - 206 && text[n] != '\0' && text[n] != '\r' && text[n] != '\n') ++n;
  pos.nmea.assign(text, n);
  pos.fix = parse_nmea(pos.nmea);
  return pos;
}

}  // namespace ndtloc::drivers
