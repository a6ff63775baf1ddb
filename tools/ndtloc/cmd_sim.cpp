// `ndtloc sim map`: a survey-quality map of a simulated world.
#include <chrono>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/sim/map_sampling.hpp"

namespace ndtloc::tools {
namespace {

struct SimMapArgs {
  std::string world, out;
  double spacing = 0.1;
  std::uint32_t seed = 1;
  std::string data = "binary_compressed";
};

void run_sim_map(const SimMapArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  const sim::World world = sim::read_world(a.world);
  const PointCloud map = sim::sample_map(world, a.spacing, a.seed);
  const io::PcdData data = a.data == "ascii" ? io::PcdData::Ascii : a.data == "binary" ? io::PcdData::Binary
                                                                                       : io::PcdData::BinaryCompressed;
  io::write_pcd(a.out, map, data);
  std::fprintf(stderr, "ndtloc: %s: %zu boxes, %zu poles and trunks, %zu crowns -> %zu points in %s (%.2f s)\n",
               world.name.c_str(), world.boxes.size(), world.cylinders.size(), world.crowns.size(), map.size(),
               a.out.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace

void add_sim_commands(CLI::App& app) {
  CLI::App* simulate = app.add_subcommand("sim", "Simulated worlds: maps (and, with the simulator, drives)");
  simulate->require_subcommand(1);
  auto a = std::make_shared<SimMapArgs>();
  CLI::App* map = simulate->add_subcommand("map", "A survey-quality map cloud of a world's static surfaces");
  map->add_option("--world", a->world, "World description (YAML, e.g. maps/demo/world.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  map->add_option("--out", a->out, "Output PCD")->required();
  map->add_option("--spacing", a->spacing, "Metres between neighbouring points")->check(CLI::PositiveNumber);
  map->add_option("--seed", a->seed, "Seed of the sampling jitter (with the world's own seed)");
  map->add_option("--data", a->data, "PCD encoding")->check(CLI::IsMember({"ascii", "binary", "binary_compressed"}));
  map->callback([a] { run_sim_map(*a); });
}

}  // namespace ndtloc::tools
