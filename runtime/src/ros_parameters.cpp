#include "ndtloc/runtime/ros_parameters.hpp"

#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "ros_parameters_impl.hpp"

namespace ndtloc::runtime {


RosParameters::RosParameters(const std::string& file, const std::string& node_name) : impl_(std::make_unique<Impl>()) {
  impl_->file = file, impl_->node = node_name;
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  for (const std::string& key : {node_name, "/" + node_name, std::string("/**")}) {
    if (root.IsMap() && root[key] && root[key]["ros__parameters"]) {
      impl_->params = root[key]["ros__parameters"];
      return;
    }
  }
  throw std::runtime_error(file + ": no '" + node_name + ": ros__parameters:' section");
}

RosParameters::RosParameters() : impl_(std::make_unique<Impl>()) {}
RosParameters::~RosParameters() = default;
RosParameters::RosParameters(RosParameters&&) noexcept = default;
RosParameters& RosParameters::operator=(RosParameters&&) noexcept = default;

RosParameters RosParameters::section(const std::string& file, const std::vector<std::string>& keys) {
  YAML::Node node;
  try {
    node = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  std::string name;
  for (const std::string& k : keys) {
    name += (name.empty() ? "" : ".") + k;
    if (!node.IsMap() || !node[k]) throw std::runtime_error(file + ": no '" + name + "' section");
    node = node[k];
  }
  if (!node.IsMap()) throw std::runtime_error(file + ": " + name + ": is not a mapping of parameters");
  RosParameters p;
  p.impl_->file = file, p.impl_->node = name, p.impl_->params = node;
  return p;
}

double RosParameters::number(const std::string& name, double fallback) const { return impl_->get(name, fallback); }
int RosParameters::integer(const std::string& name, int fallback) const { return impl_->get(name, fallback); }
bool RosParameters::flag(const std::string& name, bool fallback) const { return impl_->get(name, fallback); }
std::string RosParameters::text(const std::string& name, const std::string& fallback) const {
  return impl_->get(name, fallback);
}
std::vector<double> RosParameters::numbers(const std::string& name, std::vector<double> fallback, std::size_t count) const {
  auto v = impl_->get(name, std::move(fallback));
  if (count && v.size() != count)
    throw std::runtime_error(impl_->file + ": " + impl_->node + ": parameter '" + name + "' needs " + std::to_string(count) +
                             " numbers");
  return v;
}
std::vector<std::string> RosParameters::texts(const std::string& name, std::vector<std::string> fallback) const {
  return impl_->get(name, std::move(fallback));
}
std::vector<std::string> RosParameters::names() const {
  std::vector<std::string> out;
  if (impl_->params.IsMap())
    for (const auto& kv : impl_->params) out.push_back(kv.first.as<std::string>());
  return out;
}
const std::string& RosParameters::file() const { return impl_->file; }
const std::string& RosParameters::node() const { return impl_->node; }

std::vector<std::string> RosParameters::nodes(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  std::vector<std::string> out;
  if (root.IsMap())
    for (const auto& kv : root)
      if (kv.second.IsMap() && kv.second["ros__parameters"]) out.push_back(kv.first.as<std::string>());
  return out;
}

namespace {
std::string resolve(const std::string& file, const std::string& p) {
  if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}
}  // namespace

std::string RosParameters::path(const std::string& name, const std::string& fallback) const {
  return resolve(impl_->file, text(name, fallback));
}
std::vector<std::string> RosParameters::paths(const std::string& name) const {
  auto v = texts(name, {});
  for (auto& p : v) p = resolve(impl_->file, p);
  return v;
}

}  // namespace ndtloc::runtime
