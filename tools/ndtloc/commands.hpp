// Subcommands of the `ndtloc` command line; each registers itself on the app.
#pragma once

namespace CLI {
class App;
}

namespace ndtloc::tools {

void add_pcd_commands(CLI::App& app);
void add_align_command(CLI::App& app);
void add_decode_command(CLI::App& app);
void add_replay_command(CLI::App& app);
void add_topic_commands(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_sim_commands(CLI::App& app);  // sim map  // topic list|echo|hz|pub-pcd, static-tf

}  // namespace ndtloc::tools
