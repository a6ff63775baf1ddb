// `ndtloc fuse`: a robot_localization filter (EKF or UKF, from its own parameter file) over a
// recording, as fast as it can: the final estimate, what each input gave, the filtered trajectory.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ndtloc/runtime/recorded_fusion.hpp"
#include "progress.hpp"

namespace ndtloc::tools {
namespace {

struct FuseArgs {
  std::string bag, params, node, out;
  std::vector<std::string> static_tfs;
  bool json = false;
};

nlohmann::ordered_json input_json(const runtime::RecordedInputReport& r) {
  const fusion::InputCounters& c = r.counters;
  nlohmann::ordered_json j;
  j["topic"] = r.topic;
  j["received"] = r.messages;
  j["used"] = c.used;
  j["rejected"] = c.rejected;
  j["late"] = c.late;
  j["too_old"] = c.too_old;
  j["bad_stamp"] = c.bad_stamp;
  j["invalid"] = runtime::invalid_count(c, r.refusals);
  j["no_transform"] = r.refusals.no_transform;
  j["malformed"] = r.malformed;
  return j;
}

int run_fuse(const FuseArgs& a) {
  const std::string node = a.node.empty() ? runtime::first_filter_node(a.params) : a.node;
  if (node.empty()) throw std::runtime_error(a.params + ": no section configures a filter (odom0, imu0, pose0, ...)");
  const runtime::RosParameters params(a.params, node);
  runtime::RecordedFusionOptions o;
  o.bag = a.bag;
  o.config = runtime::read_fusion_config(params);
  if (o.config.inputs.empty()) throw std::runtime_error(a.params + ": " + node + ": no inputs (odom0, imu0, pose0, twist0)");
  for (const std::string& t : a.static_tfs) o.static_transforms.push_back(runtime::parse_static_transform(t));
  for (const std::string& k : o.config.unknown_keys)
    std::fprintf(stderr, "ndtloc fuse: %s: %s: unknown parameter '%s' (ignored)\n", a.params.c_str(), node.c_str(), k.c_str());

  std::ofstream out;
  if (!a.out.empty()) {
    out.open(a.out);
    if (!out) throw std::runtime_error(a.out + ": cannot write");
    out << "# timestamp x y z qx qy qz qw (" << o.config.world_frame << " <- " << o.config.base_link_frame << ")\n";
    out.precision(9);
    o.on_output = [&out](const runtime::FusionOutput& f) {
      const Eigen::Isometry3d t = f.world_from_base();
      const Eigen::Quaterniond q(t.linear());
      out << std::fixed << f.state.stamp << ' ' << t.translation().x() << ' ' << t.translation().y() << ' '
          << t.translation().z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
    };
  }
  Progress progress("fuse", a.json);
  o.on_progress = [&progress](double done, double total) { progress.update(done, total, "s"); };
  const runtime::RecordedFusionReport r = runtime::fuse_recording(o);
  if (out.is_open() && !out.flush()) throw std::runtime_error(a.out + ": write failed");

  const bool ukf = o.config.estimator.type == fusion::FilterType::Ukf;
  if (a.json) {
    nlohmann::ordered_json j;
    j["filter"] = ukf ? "ukf" : "ekf";
    j["node"] = node;
    if (r.final) {
      const fusion::StateVector& x = r.final->state.x;
      j["final"] = {{"stamp", r.final->state.stamp}, {"x", x(fusion::kX)},       {"y", x(fusion::kY)},
                    {"z", x(fusion::kZ)},            {"roll", x(fusion::kRoll)}, {"pitch", x(fusion::kPitch)},
                    {"yaw", x(fusion::kYaw)}};
    } else {
      j["final"] = nullptr;
    }
    j["messages"] = nlohmann::ordered_json::object();
    for (const auto& in : r.inputs) j["messages"][in.name] = input_json(in);
    j["outputs"] = r.outputs;
    j["time_jumps"] = r.time_jumps;
    j["unknown_parameters"] = o.config.unknown_keys;
    j["warnings"] = r.warnings;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const std::string& w : r.warnings) std::fprintf(stderr, "ndtloc fuse: warning: %s\n", w.c_str());
    std::printf("filter: %s (%s), %llu estimates\n", ukf ? "ukf" : "ekf", node.c_str(),
                static_cast<unsigned long long>(r.outputs));
    for (const auto& in : r.inputs) {
      const auto j = input_json(in);
      std::printf("  %-8s %-36s %s\n", in.name.c_str(), in.topic.c_str(), j.dump().c_str());
    }
    if (r.final) {
      const fusion::StateVector& x = r.final->state.x;
      std::printf("final at %.3f: x %.4f y %.4f z %.4f  roll %.4f pitch %.4f yaw %.4f (rad)\n", r.final->state.stamp,
                  x(fusion::kX), x(fusion::kY), x(fusion::kZ), x(fusion::kRoll), x(fusion::kPitch), x(fusion::kYaw));
    } else {
      std::printf("no estimate: no input gave a measurement\n");
    }
  }
  return r.final ? 0 : 1;
}

}  // namespace

void add_fuse_command(CLI::App& app) {
  auto a = std::make_shared<FuseArgs>();
  CLI::App* c = app.add_subcommand("fuse", "A robot_localization EKF/UKF over a recording, as fast as it can");
  c->add_option("--bag", a->bag, "Recording (.bag, .db3, .mcap or a rosbag2 directory)")->required();
  c->add_option("--params-file", a->params, "robot_localization's ROS 2 parameter file")->required()->check(CLI::ExistingFile);
  c->add_option("--node", a->node, "The file's section to use (default: the first that configures a filter)");
  c->add_option("--static-tf", a->static_tfs,
                "\"x y z roll pitch yaw parent child\" (or x y z qx qy qz qw parent child); repeatable");
  c->add_option("--out", a->out, "The filtered trajectory (TUM: stamp x y z qx qy qz qw)");
  c->add_flag("--json", a->json, "One JSON object: filter, final, messages per input");
  c->callback([a] {
    if (const int rc = run_fuse(*a)) std::exit(rc);
  });
}

}  // namespace ndtloc::tools
