// The configuration readers' shared parts (private to runtime): typed YAML values with errors that
// name the file and the key, and the matcher session's sections, which the daemon's file and a
// node's ROS parameters share.
#pragma once

#include <algorithm>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "ndtloc/runtime/session_options.hpp"

namespace ndtloc::runtime::detail {

struct Reader {
  std::string file;
  std::filesystem::path dir;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(file + ": " + key + ": " + what);
  }
  template <class T> void get(const YAML::Node& n, const char* section, const char* key, T& value) const {
    const YAML::Node v = n[key];
    if (!v) return;
    try {
      value = v.as<T>();
    } catch (const YAML::Exception&) {
      fail(std::string(section) + "." + key, "'" + YAML::Dump(v) + "' is not a valid value");
    }
  }
  void path(const YAML::Node& n, const char* section, const char* key, std::string& value) const {
    std::string p;
    get(n, section, key, p);
    if (!p.empty()) value = std::filesystem::path(p).is_absolute() ? p : (dir / p).lexically_normal().string();
  }
  // A key of `n` not among `keys`: a typo would otherwise pass unseen.
  void only(const YAML::Node& n, const char* section, std::initializer_list<const char*> keys) const {
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (std::none_of(keys.begin(), keys.end(), [&](const char* known) { return k == known; }))
        fail(std::string(section) + "." + k, "unknown key");
    }
  }
  std::vector<double> numbers(const YAML::Node& n, const char* section, const char* key, std::size_t count) const {
    std::vector<double> v;
    get(n, section, key, v);
    if (n[key] && v.size() != count) fail(std::string(section) + "." + key, "needs " + std::to_string(count) + " numbers");
    return v;
  }
};


// map.resolution, frames (map, odom, base_link, sensor, publish_tf), ground_truth, odometry, imu,
// initial_pose, ndt, localizer, realtime, output.trajectory: what SessionOptions holds.
void read_session_sections(const YAML::Node& root, const Reader& r, SessionOptions& o);

}  // namespace ndtloc::runtime::detail
