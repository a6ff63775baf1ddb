// Ouster sensor metadata JSON, in the flat (firmware 2.0-era) and nested (SDK 0.x+) forms.
// nlohmann/json is Debian's well-kept JSON library; it stays in this one file.
#include <array>
#include <cctype>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ndtloc/drivers/ouster.hpp"

namespace ndtloc::drivers {
namespace {

using nlohmann::json;

[[noreturn]] void fail(std::string_view name, const std::string& what) {
  throw std::runtime_error(std::string(name) + ": " + what);
}

// The first of `paths` present in the document ("a/b" reaches into objects).
const json* find(const json& root, std::initializer_list<const char*> paths) {
  for (const char* path : paths) {
    const json* node = &root;
    std::string_view rest = path;
    while (node && !rest.empty()) {
      const auto slash = rest.find('/');
      const std::string key(rest.substr(0, slash));
      node = node->is_object() && node->contains(key) ? &(*node)[key] : nullptr;
      rest = slash == std::string_view::npos ? std::string_view{} : rest.substr(slash + 1);
    }
    if (node && !node->is_null()) return node;
  }
  return nullptr;
}

template <class T> struct is_std_array : std::false_type {};
template <class U, std::size_t N> struct is_std_array<std::array<U, N>> : std::true_type {};
template <class T> struct is_std_vector : std::false_type {};
template <class U> struct is_std_vector<std::vector<U>> : std::true_type {};

// A value of type T, checked: an integer must be a JSON integer in T's range, a real a JSON number,
// a list an array (of N entries for std::array). nlohmann's own get<int>() of 6.7e58 is a cast out of
// range (undefined behaviour, found by fuzz_ouster) and of a string throws its own exception.
template <class T> T as(const json& n, std::string_view name, const std::string& what) {
  if constexpr (std::is_integral_v<T>) {
    bool fits = false;
    if (n.is_number_unsigned()) fits = n.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    else if (n.is_number_integer()) {
      const std::int64_t v = n.get<std::int64_t>();
      fits = std::is_signed_v<T> ? v >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                       v <= static_cast<std::int64_t>(std::numeric_limits<T>::max())
                                 : v >= 0 && static_cast<std::uint64_t>(v) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    }
    if (!fits) fail(name, "'" + what + "' is not an integer in range: " + n.dump().substr(0, 40));
    return n.get<T>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!n.is_number()) fail(name, "'" + what + "' is not a number");
    return n.get<T>();
  } else if constexpr (is_std_array<T>::value || is_std_vector<T>::value) {
    if (!n.is_array()) fail(name, "'" + what + "' is not a list");
    T out{};
    if constexpr (is_std_array<T>::value) {
      if (n.size() != out.size()) fail(name, "'" + what + "' has " + std::to_string(n.size()) + " entries, not " + std::to_string(out.size()));
      for (std::size_t i = 0; i < out.size(); ++i) out[i] = as<typename T::value_type>(n[i], name, what);
    } else {
      for (const json& e : n) out.push_back(as<typename T::value_type>(e, name, what));
    }
    return out;
  }
}

template <class T> T get(const json& root, std::string_view name, std::initializer_list<const char*> paths) {
  const json* n = find(root, paths);
  if (!n) fail(name, std::string("missing '") + *paths.begin() + "'");
  return as<T>(*n, name, *paths.begin());
}

}  // namespace

OusterMetadata parse_ouster_metadata(std::string_view text, std::string_view name) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    fail(name, std::string("not valid JSON: ") + e.what());
  }
  OusterMetadata m;
  if (const json* p = find(root, {"prod_line", "sensor_info/prod_line"}); p && p->is_string()) m.prod_line = *p;
  std::string profile;
  if (const json* p = find(root, {"data_format/udp_profile_lidar", "lidar_data_format/udp_profile_lidar",
                                  "config_params/udp_profile_lidar"});
      p && p->is_string())
    profile = *p;
  // An unknown lidar profile does not make the file unreadable (an IMU-only capture still decodes);
  // the decoder refuses that profile's lidar packets with a reason.
  if (const auto parsed = parse_ouster_profile(profile))
    m.profile = *parsed;
  else
    m.unsupported_profile = profile;
  if (const json* f = find(root, {"build_rev", "sensor_info/build_rev"}); f && f->is_string()) m.firmware = *f;
  if (const json* f = find(root, {"image_rev", "sensor_info/image_rev"}); f && f->is_string() && m.firmware.rfind("v", 0) != 0)
    m.firmware = *f;
  // Firmware 3.x and later carry a CRC-64 in the lidar packet footer.
  for (std::size_t v = m.firmware.find('v'); v != std::string::npos; v = m.firmware.find('v', v + 1)) {
    if (v + 1 < m.firmware.size() && std::isdigit(static_cast<unsigned char>(m.firmware[v + 1]))) {
      m.crc = m.firmware[v + 1] >= '3' || (v + 2 < m.firmware.size() && std::isdigit(static_cast<unsigned char>(m.firmware[v + 2])));
      break;
    }
  }
  if (const json* p = find(root, {"udp_port_lidar", "config_params/udp_port_lidar"}); p && p->is_number_unsigned())
    m.udp_port_lidar = as<std::uint16_t>(*p, name, "udp_port_lidar");
  if (const json* p = find(root, {"udp_port_imu", "config_params/udp_port_imu"}); p && p->is_number_unsigned())
    m.udp_port_imu = as<std::uint16_t>(*p, name, "udp_port_imu");
  m.pixels_per_column = get<std::size_t>(root, name, {"data_format/pixels_per_column", "lidar_data_format/pixels_per_column"});
  m.columns_per_packet = get<std::size_t>(root, name, {"data_format/columns_per_packet", "lidar_data_format/columns_per_packet"});
  m.columns_per_frame = get<std::size_t>(root, name, {"data_format/columns_per_frame", "lidar_data_format/columns_per_frame"});
  if (const json* mode = find(root, {"lidar_mode", "config_params/lidar_mode"}); mode && mode->is_string()) {
    const std::string text = *mode;
    if (const auto x = text.find('x'); x != std::string::npos) {
      try {
        m.frame_rate_hz = std::stoi(text.substr(x + 1));
      } catch (const std::exception&) {
        fail(name, "lidar_mode '" + text + "' is not WxR");
      }
    }
  }
  m.column_window = {0, m.columns_per_frame ? m.columns_per_frame - 1 : 0};
  if (const json* w = find(root, {"data_format/column_window", "lidar_data_format/column_window"}))
    m.column_window = as<std::array<std::size_t, 2>>(*w, name, "column_window");
  if (const json* s = find(root, {"data_format/pixel_shift_by_row", "lidar_data_format/pixel_shift_by_row"}))
    m.pixel_shift_by_row = as<std::vector<int>>(*s, name, "pixel_shift_by_row");
  m.beam_altitude_angles = get<std::vector<double>>(root, name, {"beam_altitude_angles", "beam_intrinsics/beam_altitude_angles"});
  m.beam_azimuth_angles = get<std::vector<double>>(root, name, {"beam_azimuth_angles", "beam_intrinsics/beam_azimuth_angles"});
  if (m.beam_altitude_angles.size() != m.pixels_per_column || m.beam_azimuth_angles.size() != m.pixels_per_column)
    fail(name, "beam angle lists do not have pixels_per_column entries");
  if (m.columns_per_frame == 0 || m.columns_per_packet == 0 || m.columns_per_frame > 4096 || m.pixels_per_column > 256)
    fail(name, "implausible frame layout");

  // beam_to_lidar: given, or identity with the beam origin offset in (0, 3).
  m.beam_to_lidar = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (const json* b = find(root, {"beam_to_lidar_transform", "beam_intrinsics/beam_to_lidar_transform"})) {
    m.beam_to_lidar = as<std::array<double, 16>>(*b, name, "beam_to_lidar_transform");
  } else {
    double origin = 12.163;  // gen-1 sensors
    if (m.prod_line.rfind("OS-0", 0) == 0) origin = 27.67;
    if (m.prod_line.rfind("OS-1", 0) == 0) origin = 15.806;
    if (m.prod_line.rfind("OS-2", 0) == 0) origin = 13.762;
    if (const json* o = find(root, {"lidar_origin_to_beam_origin_mm", "beam_intrinsics/lidar_origin_to_beam_origin_mm"}))
      origin = as<double>(*o, name, "lidar_origin_to_beam_origin_mm");
    m.beam_to_lidar[3] = origin;
  }
  m.lidar_to_sensor = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
  if (const json* t = find(root, {"lidar_to_sensor_transform", "lidar_intrinsics/lidar_to_sensor_transform"}))
    m.lidar_to_sensor = as<std::array<double, 16>>(*t, name, "lidar_to_sensor_transform");
  return m;
}

OusterMetadata read_ouster_metadata(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream s;
  s << in.rdbuf();
  return parse_ouster_metadata(s.str(), path);
}

std::string ouster_metadata_json(const OusterMetadata& m) {
  const std::string mode = std::to_string(m.columns_per_frame) + "x" + std::to_string(m.frame_rate_hz);
  const std::string profile(to_string(m.profile));
  json root;
  root["sensor_info"] = {{"prod_line", m.prod_line}, {"build_rev", m.firmware}, {"image_rev", "ouster-" + m.firmware},
                         {"prod_sn", "122201000"}, {"status", "RUNNING"}};
  root["config_params"] = {{"lidar_mode", mode},
                           {"udp_port_lidar", m.udp_port_lidar},
                           {"udp_port_imu", m.udp_port_imu},
                           {"udp_profile_lidar", profile},
                           {"udp_profile_imu", "LEGACY"}};
  root["lidar_data_format"] = {{"pixels_per_column", m.pixels_per_column},
                               {"columns_per_packet", m.columns_per_packet},
                               {"columns_per_frame", m.columns_per_frame},
                               {"column_window", m.column_window},
                               {"pixel_shift_by_row", m.pixel_shift_by_row},
                               {"udp_profile_lidar", profile},
                               {"udp_profile_imu", "LEGACY"}};
  root["beam_intrinsics"] = {{"beam_altitude_angles", m.beam_altitude_angles},
                             {"beam_azimuth_angles", m.beam_azimuth_angles},
                             {"beam_to_lidar_transform", m.beam_to_lidar},
                             {"lidar_origin_to_beam_origin_mm", m.beam_to_lidar[3]}};
  root["lidar_intrinsics"] = {{"lidar_to_sensor_transform", m.lidar_to_sensor}};
  root["imu_intrinsics"] = {{"imu_to_sensor_transform",
                             std::array<double, 16>{1, 0, 0, 6.253, 0, 1, 0, -11.775, 0, 0, 1, 7.645, 0, 0, 0, 1}}};
  return root.dump(2) + "\n";
}

}  // namespace ndtloc::drivers
