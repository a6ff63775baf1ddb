// RosParameters' state, shared with the session options' reader (private to runtime).
#pragma once

#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "ndtloc/runtime/ros_parameters.hpp"

namespace ndtloc::runtime {

struct RosParameters::Impl {
  std::string file, node;
  YAML::Node params;

  template <class T> T get(const std::string& name, T fallback) const {
    const YAML::Node v = params[name];
    if (!v) return fallback;
    try {
      return v.as<T>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(file + ": " + node + ": parameter '" + name + "' has the wrong type ('" + YAML::Dump(v) + "')");
    }
  }
};

}  // namespace ndtloc::runtime
