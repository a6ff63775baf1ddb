// Velodyne calibration files: the YAML of the ROS velodyne driver and nebula.
#include <fstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "ndtloc/drivers/velodyne.hpp"

namespace ndtloc::drivers {

VelodyneCalibration read_velodyne_calibration(const std::string& path, VelodyneModel model) {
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
  }
  // The distance unit is fixed by the model's protocol; files disagree (nebula's VLS128.yaml says
  // 0.007 while the sensor counts 4 mm, and every driver uses the protocol's value), so the file's
  // distance_resolution is not used.
  c.finalize();
  return c;
}

}  // namespace ndtloc::drivers
