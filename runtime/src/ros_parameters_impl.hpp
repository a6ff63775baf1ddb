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

  // `a.b` is the key "a.b", or b nested under a (ROS 2 reads nested mappings as dotted names).
  YAML::Node lookup(const std::string& name) const {
    if (const YAML::Node v = params[name]) return v;
    YAML::Node n;
    n.reset(params);  // reset, not =: assigning a YAML::Node writes into the node it refers to
    for (std::size_t start = 0;;) {
      const std::size_t dot = name.find('.', start);
      const std::string key = name.substr(start, dot == std::string::npos ? dot : dot - start);
      const YAML::Node& here = n;
      if (!here.IsMap() || !here[key]) return YAML::Node(YAML::NodeType::Undefined);
      n.reset(here[key]);
      if (dot == std::string::npos) return n;
      start = dot + 1;
    }
  }
  template <class T> T get(const std::string& name, T fallback) const {
    const YAML::Node v = lookup(name);
    if (!v.IsDefined()) return fallback;
    try {
      return v.as<T>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(file + ": " + node + ": parameter '" + name + "' has the wrong type ('" + YAML::Dump(v) + "')");
    }
  }
};

}  // namespace ndtloc::runtime
