// ekf_node and ukf_node: robot_localization's state estimation nodes, reading its parameter files
// (`--params-file F`, also after `--ros-args`; `-r __node:=NAME` picks the section, else the file's
// first section that configures a filter). Unknown parameters are listed once, not fatal.
#include <cstdio>

#include "ndtloc/runtime/fusion_node.hpp"
#include "ndtloc/runtime/node_main.hpp"

#ifndef NDTLOC_FILTER_UKF
#define NDTLOC_FILTER_UKF 0
#endif

namespace {

using namespace ndtloc;

constexpr const char* kName = NDTLOC_FILTER_UKF ? "ukf_filter_node" : "ekf_filter_node";

void run(const runtime::RosParameters& p, transport::Participant& participant) {
  runtime::FusionNodeOptions o;
  o.config = runtime::read_fusion_config(p);
  // The executable decides the filter, as robot_localization's ekf_node and ukf_node do.
  o.config.estimator.type = NDTLOC_FILTER_UKF ? fusion::FilterType::Ukf : fusion::FilterType::Ekf;
  o.use_sim_time = p.flag("use_sim_time", false);
  o.node_name = p.node();
  for (const std::string& k : o.config.unknown_keys)
    std::fprintf(stderr, "%s: %s: unknown parameter '%s' (ignored)\n", kName, p.file().c_str(), k.c_str());
  if (o.config.inputs.empty()) std::fprintf(stderr, "%s: no inputs configured (odom0, imu0, pose0, twist0)\n", kName);
  runtime::FusionNode node(participant, std::move(o));
  runtime::spin();
  std::fprintf(stderr, "%s: %s\n", kName, node.counts_text().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  return runtime::node_main(argc, argv, kName,
                            NDTLOC_FILTER_UKF ? "robot_localization's UKF (ndtloc)" : "robot_localization's EKF (ndtloc)",
                            run, runtime::first_filter_node);
}
