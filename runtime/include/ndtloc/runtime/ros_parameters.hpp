// A node's parameters from a ROS 2 parameter file (`node_name: ros__parameters: {...}`, what
// `ros2 run ... --ros-args --params-file F` reads), so a ROS 2 user can read and reuse it.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace ndtloc::runtime {

struct SessionOptions;
struct FusionConfig;

class RosParameters {
 public:
  // Reads `node_name`'s parameters (or those under "/**", ROS' wildcard). Throws std::runtime_error
  // naming the file when it cannot be read or has no such node. Relative file parameters resolve
  // against the file's directory (path()).
  RosParameters(const std::string& file, const std::string& node_name);
  ~RosParameters();
  RosParameters(RosParameters&&) noexcept;
  RosParameters& operator=(RosParameters&&) noexcept;

  // The value, or `fallback` when absent; throws std::runtime_error naming the file, node and
  // parameter when it is there with the wrong type.
  double number(const std::string& name, double fallback) const;
  int integer(const std::string& name, int fallback) const;
  bool flag(const std::string& name, bool fallback) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  std::vector<double> numbers(const std::string& name, std::vector<double> fallback, std::size_t count = 0) const;
  std::vector<std::string> texts(const std::string& name, std::vector<std::string> fallback) const;
  // A file parameter, relative to the parameter file's directory.
  std::string path(const std::string& name, const std::string& fallback = "") const;
  std::vector<std::string> paths(const std::string& name) const;

 // The node's parameter names, in file order.
  std::vector<std::string> names() const;
  const std::string& file() const;
  const std::string& node() const;

  // The node sections of a parameter file, in file order.
  static std::vector<std::string> nodes(const std::string& file);
  // The mapping at `keys` under the file's root, read as a node's parameters (the daemon's
  // `fusion: {ekf_local: {...}}` has robot_localization's keys without ros__parameters); errors name
  // it by the keys joined with dots. Throws std::runtime_error when there is no such mapping.
  static RosParameters section(const std::string& file, const std::vector<std::string>& keys);

 private:
  RosParameters();
  friend SessionOptions read_session_options(const RosParameters&);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::runtime
