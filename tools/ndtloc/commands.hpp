// Subcommands of the `ndtloc` command line; each registers itself on the app.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "ndtloc/core/trajectory.hpp"

namespace CLI {
class App;
}

namespace ndtloc::tools {

void add_pcd_commands(CLI::App& app);
void add_align_command(CLI::App& app);
void add_align2d_command(CLI::App& app);  // the 2-D NDT
void add_decode_command(CLI::App& app);
void add_replay_command(CLI::App& app);
void add_topic_commands(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_sim_commands(CLI::App& app);  // sim map|drive
void add_sim_sequence_command(CLI::App* sim);  // sim sequence: keyframes as SLAM shares them
void add_sim_planar_commands(CLI::App* sim);  // sim occupancy|scan2d
void add_run_command(CLI::App& app);   // the daemon
void add_bag_commands(CLI::App& app);  // bag info|play|record|convert
void add_bag_dds_commands(CLI::App* bag);  // bag play|record
void add_map_commands(CLI::App& app);  // map build
void add_localize_command(CLI::App& app);  // the daemon over a recording, as fast as it can
void add_fuse_command(CLI::App& app);  // a robot_localization filter over a recording
void add_globalize_command(CLI::App& app);  // global localization of a scan
void add_view_command(CLI::App& app);  // the browser viewer over DDS

// `ndtloc eval`'s report, for the daemon's final report too.
nlohmann::ordered_json evaluation_json(const TrajectoryErrors& errors, const EvalOptions& options);
void print_evaluation(const TrajectoryErrors& errors, const EvalOptions& options);

}  // namespace ndtloc::tools
