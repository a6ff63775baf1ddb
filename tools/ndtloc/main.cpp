// ndtloc: the command line of the ndtloc localization engine.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ndtloc: real-time LiDAR localization with NDT"};
  app.require_subcommand(1);
  ndtloc::tools::add_pcd_commands(app);
  ndtloc::tools::add_align_command(app);
  ndtloc::tools::add_align2d_command(app);
  ndtloc::tools::add_decode_command(app);
  ndtloc::tools::add_replay_command(app);
  ndtloc::tools::add_topic_commands(app);
  ndtloc::tools::add_eval_command(app);
  ndtloc::tools::add_sim_commands(app);
  ndtloc::tools::add_run_command(app);
  ndtloc::tools::add_bag_commands(app);
  ndtloc::tools::add_map_commands(app);
  ndtloc::tools::add_localize_command(app);
  ndtloc::tools::add_fuse_command(app);
  ndtloc::tools::add_globalize_command(app);
  ndtloc::tools::add_view_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ndtloc: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
