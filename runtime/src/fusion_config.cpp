#include "ndtloc/runtime/fusion_config.hpp"

#include <algorithm>
#include <regex>
#include <set>
#include <stdexcept>

namespace ndtloc::runtime {
namespace {

// Keys robot_localization reads that change nothing here: sim time is the caller's clock, debug
// output goes to our own logs, control input is not implemented (listed as unknown if used).
const std::set<std::string> kAccepted = {
    "use_sim_time", "clear_params", "debug", "debug_out_file", "disabled_at_startup",
    "permit_corrected_publication", "base_link_frame_output", "tf_prefix",
};

// A parameter file's view that remembers what was read, so that the rest can be listed.
struct Params {
  const RosParameters& p;
  std::set<std::string> read;
  double number(const std::string& k, double d) { return read.insert(k), p.number(k, d); }
  bool flag(const std::string& k, bool d) { return read.insert(k), p.flag(k, d); }
  int integer(const std::string& k, int d) { return read.insert(k), p.integer(k, d); }
  std::string text(const std::string& k, const std::string& d) { return read.insert(k), p.text(k, d); }
  std::vector<double> numbers(const std::string& k, std::size_t count) {
    read.insert(k);
    return p.numbers(k, {}, 0).empty() ? std::vector<double>{} : p.numbers(k, {}, count);
  }
  fusion::StateMatrix matrix(const std::string& k, const fusion::StateMatrix& d) {
    const auto v = numbers(k, fusion::kStateSize * fusion::kStateSize);
    if (v.empty()) return d;
    return Eigen::Map<const Eigen::Matrix<double, 15, 15, Eigen::RowMajor>>(v.data());
  }
  fusion::UpdateMask mask(const std::string& k) {
    read.insert(k);
    fusion::UpdateMask m{};
    const std::vector<std::string> v = p.texts(k, {});  // YAML booleans read as their text
    if (v.empty()) return m;
    if (v.size() != fusion::kStateSize)
      throw std::runtime_error(p.file() + ": " + p.node() + ": parameter '" + k + "' needs 15 booleans");
    for (int i = 0; i < fusion::kStateSize; ++i) {
      const std::string& b = v[i];
      if (b == "true" || b == "True" || b == "TRUE" || b == "1")
        m[i] = true;
      else if (!(b == "false" || b == "False" || b == "FALSE" || b == "0"))
        throw std::runtime_error(p.file() + ": " + p.node() + ": parameter '" + k + "' item " + std::to_string(i) +
                                 " ('" + b + "') is not a boolean");
    }
    return m;
  }
};

const char* kind_prefix(FusionInputKind k) {
  switch (k) {
    case FusionInputKind::Odometry: return "odom";
    case FusionInputKind::Twist: return "twist";
    case FusionInputKind::Imu: return "imu";
    case FusionInputKind::Pose: return "pose";
  }
  return "";
}

}  // namespace

FusionConfig read_fusion_config(const RosParameters& parameters) {
  Params p{parameters, {}};
  FusionConfig c;
  fusion::EstimatorOptions& e = c.estimator;
  const std::string type = p.text("filter_type", "ekf");
  if (type != "ekf" && type != "ukf")
    throw std::runtime_error(parameters.file() + ": " + parameters.node() + ": filter_type '" + type +
                             "' is neither ekf nor ukf");
  e.type = type == "ukf" ? fusion::FilterType::Ukf : fusion::FilterType::Ekf;
  e.ukf.alpha = p.number("alpha", e.ukf.alpha);
  e.ukf.kappa = p.number("kappa", e.ukf.kappa);
  e.ukf.beta = p.number("beta", e.ukf.beta);
  c.frequency = p.number("frequency", c.frequency);
  e.sensor_timeout_s = p.number("sensor_timeout", 1.0 / c.frequency);
  e.two_d_mode = p.flag("two_d_mode", false);
  e.smooth_lagged_data = p.flag("smooth_lagged_data", false);
  e.history_length_s = p.number("history_length", 0.0);
  e.reset_on_time_jump = p.flag("reset_on_time_jump", false);
  e.dynamic_process_noise = p.flag("dynamic_process_noise_covariance", false);
  e.process_noise = p.matrix("process_noise_covariance", e.process_noise);
  e.initial_covariance = p.matrix("initial_estimate_covariance", e.initial_covariance);
  if (const auto s = p.numbers("initial_state", fusion::kStateSize); !s.empty())
    e.initial_state = Eigen::Map<const fusion::StateVector>(s.data());
  c.map_frame = p.text("map_frame", c.map_frame);
  c.odom_frame = p.text("odom_frame", c.odom_frame);
  c.base_link_frame = p.text("base_link_frame", c.base_link_frame);
  c.world_frame = p.text("world_frame", c.odom_frame);
  if (c.world_frame != c.map_frame && c.world_frame != c.odom_frame)
    throw std::runtime_error(parameters.file() + ": " + parameters.node() + ": world_frame '" + c.world_frame +
                             "' is neither map_frame nor odom_frame");
  c.publish_tf = p.flag("publish_tf", true);
  c.publish_acceleration = p.flag("publish_acceleration", false);
  c.predict_to_current_time = p.flag("predict_to_current_time", false);
  c.print_diagnostics = p.flag("print_diagnostics", true);
  c.transform_time_offset = p.number("transform_time_offset", 0.0);
  c.transform_timeout = p.number("transform_timeout", 0.0);
  const double gravity = p.number("gravitational_acceleration", 9.80665);

  const std::vector<std::string> names = parameters.names();
  int source = 0;
  for (FusionInputKind kind : {FusionInputKind::Odometry, FusionInputKind::Twist, FusionInputKind::Imu,
                               FusionInputKind::Pose}) {
    const std::regex topic_key(std::string(kind_prefix(kind)) + "([0-9]+)");
    std::vector<int> numbers;
    for (const std::string& n : names) {
      std::smatch m;
      if (!std::regex_match(n, m, topic_key)) continue;
      // robot_localization numbers its sensors odom0, odom1, ...: a number of more digits than any
      // configuration has is refused (found by fuzz_config: stoi of 120 eights threw out_of_range).
      if (m[1].length() > 4)
        throw std::runtime_error(parameters.file() + ": " + parameters.node() + ": parameter '" + n.substr(0, 40) +
                                 "...': a sensor number of more than 4 digits");
      numbers.push_back(std::stoi(m[1]));
    }
    std::sort(numbers.begin(), numbers.end());
    for (int number : numbers) {
      FusionInput in;
      in.kind = kind;
      in.name = kind_prefix(kind) + std::to_string(number);
      in.topic = p.text(in.name, "");
      fusion::InputConfig& ic = in.config;
      ic.mask = p.mask(in.name + "_config");
      ic.differential = p.flag(in.name + "_differential", false);
      ic.relative = p.flag(in.name + "_relative", false);
      in.queue_size = p.integer(in.name + "_queue_size", 1);
      p.flag(in.name + "_nodelay", false);
      constexpr double inf = std::numeric_limits<double>::infinity();
      const auto sigmas = [&](const std::string& key) {
        const double v = p.number(key, inf);
        return v >= std::numeric_limits<double>::max() ? inf : v;
      };
      if (kind == FusionInputKind::Pose || kind == FusionInputKind::Twist) {
        const double t = sigmas(in.name + "_rejection_threshold");
        ic.pose_rejection_sigmas = ic.twist_rejection_sigmas = t;
      } else {
        ic.pose_rejection_sigmas = sigmas(in.name + "_pose_rejection_threshold");
        ic.twist_rejection_sigmas = sigmas(in.name + "_twist_rejection_threshold");
      }
      if (kind == FusionInputKind::Imu) {
        ic.acceleration_rejection_sigmas = sigmas(in.name + "_linear_acceleration_rejection_threshold");
        ic.remove_gravitational_acceleration = p.flag(in.name + "_remove_gravitational_acceleration", false);
      }
      if (kind == FusionInputKind::Odometry || kind == FusionInputKind::Pose) p.flag(in.name + "_pose_use_child_frame", false);
      ic.gravity = gravity;
      ic.source = source++;
      c.inputs.push_back(std::move(in));
    }
  }
  for (const std::string& n : names)
    if (!p.read.count(n) && !kAccepted.count(n)) c.unknown_keys.push_back(n);
  return c;
}

std::vector<std::string> filter_nodes(const std::string& file) {
  const std::regex input_key("(odom|twist|imu|pose)[0-9]+");
  std::vector<std::string> out;
  for (const std::string& node : RosParameters::nodes(file)) {
    const RosParameters p(file, node);
    for (const std::string& n : p.names())
      if (n == "filter_type" || std::regex_match(n, input_key)) {
        out.push_back(node);
        break;
      }
  }
  return out;
}

std::string first_filter_node(const std::string& file) {
  const auto nodes = filter_nodes(file);
  return nodes.empty() ? std::string() : nodes.front();
}

}  // namespace ndtloc::runtime
