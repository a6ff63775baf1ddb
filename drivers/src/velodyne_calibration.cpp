// Velodyne calibration files: the YAML of the ROS velodyne driver and nebula.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "ndtloc/drivers/velodyne.hpp"

namespace ndtloc::drivers {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// The number between <tag> and </tag> inside [begin, end), if any.
std::optional<double> xml_number(std::string_view block, std::string_view tag) {
  const std::string open = "<" + std::string(tag) + ">", close = "</" + std::string(tag) + ">";
  const auto a = block.find(open);
  if (a == std::string_view::npos) return std::nullopt;
  const auto b = block.find(close, a);
  if (b == std::string_view::npos) return std::nullopt;
  const std::string text(block.substr(a + open.size(), b - a - open.size()));
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return std::nullopt;
  return v;
}

// VeloView's calibration XML (a boost serialization archive): one <px> per laser, angles in degrees,
// distances and offsets in centimetres. Files list 64 lasers even for 16- and 32-laser models.
VelodyneCalibration read_veloview_xml(const std::string& path, VelodyneModel model, std::size_t lasers) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  VelodyneCalibration c;
  c.distance_resolution = velodyne_distance_resolution(model);
  c.lasers.resize(lasers);
  std::vector<bool> seen(lasers);
  std::size_t found = 0;
  for (std::size_t at = text.find("<px"); at != std::string::npos; at = text.find("<px", at + 3)) {
    const auto end = text.find("</px>", at);
    if (end == std::string::npos) throw std::runtime_error(path + ": unterminated <px> element");
    const std::string_view block(text.data() + at, end - at);
    const auto id = xml_number(block, "id_");
    if (!id) throw std::runtime_error(path + ": a <px> without <id_>");
    if (*id < 0 || *id >= static_cast<double>(lasers)) continue;  // beyond this model's lasers
    const auto i = static_cast<std::size_t>(*id);
    if (seen[i]) throw std::runtime_error(path + ": laser " + std::to_string(i) + " given twice");
    seen[i] = true;
    ++found;
    VelodyneLaser& l = c.lasers[i];
    l.vertical = xml_number(block, "vertCorrection_").value_or(0) * kDegToRad;
    l.rotation = xml_number(block, "rotCorrection_").value_or(0) * kDegToRad;
    l.distance_offset = xml_number(block, "distCorrection_").value_or(0) * 0.01;
    l.vertical_offset = xml_number(block, "vertOffsetCorrection_").value_or(0) * 0.01;
    l.horizontal_offset = xml_number(block, "horizOffsetCorrection_").value_or(0) * 0.01;
  }
  if (found != lasers)
    throw std::runtime_error(path + ": " + std::to_string(found) + " lasers, " + std::string(to_string(model)) +
                             " has " + std::to_string(lasers));
  c.finalize();
  return c;
}

}  // namespace

VelodyneCalibration read_velodyne_calibration(const std::string& path, VelodyneModel model) {
  // Models without built-in tables: HDL-64E has 64 lasers, VLS-128 128.
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".xml") == 0) {
    const auto builtin = default_velodyne_calibration(model);
    return read_veloview_xml(path, model,
                             builtin ? builtin->lasers.size()
                                     : (model == VelodyneModel::VLS128 ? std::size_t{128} : std::size_t{64}));
  }
  VelodyneCalibration c;
  c.distance_resolution = velodyne_distance_resolution(model);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": not a readable YAML calibration: " + e.what());
  }
  const YAML::Node lasers = root["lasers"];
  if (!lasers || !lasers.IsSequence() || lasers.size() == 0)
    throw std::runtime_error(path + ": no 'lasers' list");
  c.lasers.resize(lasers.size());
  std::vector<bool> seen(lasers.size());
  for (std::size_t k = 0; k < lasers.size(); ++k) {
    const YAML::Node& n = lasers[k];
    auto number = [&](const char* key, double fallback) {
      const YAML::Node v = n[key];
      if (!v) return fallback;
      try {
        return v.as<double>();
      } catch (const YAML::Exception&) {
        throw std::runtime_error(path + ": laser entry " + std::to_string(k) + ": '" + key + "' is not a number");
      }
    };
    const double id = number("laser_id", static_cast<double>(k));
    if (id < 0 || id >= static_cast<double>(lasers.size()) || seen[static_cast<std::size_t>(id)])
      throw std::runtime_error(path + ": laser entry " + std::to_string(k) + ": bad or repeated laser_id");
    seen[static_cast<std::size_t>(id)] = true;
    VelodyneLaser& l = c.lasers[static_cast<std::size_t>(id)];
    l.vertical = number("vert_correction", 0);
    l.rotation = number("rot_correction", 0);
    l.distance_offset = number("dist_correction", 0);
    l.vertical_offset = number("vert_offset_correction", 0);
    l.horizontal_offset = number("horiz_offset_correction", 0);
    // Only the HDL-64E has a two-point distance model; other files carry the keys as zeros.
    l.two_point = (model == VelodyneModel::HDL64E_S2 || model == VelodyneModel::HDL64E_S3) &&
                  n["dist_correction_x"] && n["dist_correction_y"];
    l.distance_offset_x = number("dist_correction_x", 0);
    l.distance_offset_y = number("dist_correction_y", 0);
    l.focal_distance = number("focal_distance", 0);
    l.focal_slope = number("focal_slope", 0);
    l.min_intensity = number("min_intensity", 0);
    l.max_intensity = number("max_intensity", 255);
  }
  // The distance unit is fixed by the model's protocol; files disagree (nebula's VLS128.yaml says
  // 0.007 while the sensor counts 4 mm, and every driver uses the protocol's value), so the file's
  // distance_resolution is not used.
  c.finalize();
  return c;
}

void VelodyneCalibration::finalize() {
  std::vector<std::size_t> order(lasers.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return lasers[a].vertical < lasers[b].vertical; });
  for (std::size_t r = 0; r < order.size(); ++r) lasers[order[r]].ring = static_cast<std::uint16_t>(r);
  for (auto& l : lasers) {
    l.cos_vertical = std::cos(l.vertical), l.sin_vertical = std::sin(l.vertical);
    l.cos_rotation = std::cos(l.rotation), l.sin_rotation = std::sin(l.rotation);
  }
}

VelodyneCalibration velodyne_calibration_for(VelodyneModel model, const std::string& path) {
  if (!path.empty()) return read_velodyne_calibration(path, model);
  auto calibration = default_velodyne_calibration(model);
  if (!calibration) throw std::runtime_error(std::string(to_string(model)) + " has no built-in calibration: give its file");
  return std::move(*calibration);
}

}  // namespace ndtloc::drivers
