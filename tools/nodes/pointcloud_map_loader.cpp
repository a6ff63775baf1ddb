// pointcloud_map_loader: loads a PCD map (or several, or a tiled map's directory) and publishes it
// once, latched, on /map (sensor_msgs/PointCloud2, frame `map`), optionally downsampled for display
// (enable_whole_load, on by default). For a tiled map's directory it also serves Autoware's map
// loading (enable_partial_load, on by default for one): /map/get_partial_pointcloud_map and
// /map/get_differential_pointcloud_map answer with the tiles a disk reaches, read when asked, so a
// scan matcher holds only what is around the vehicle. Runs until stopped.
#include <chrono>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/runtime/map_service.hpp"
#include "ndtloc/runtime/node_main.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace {

using namespace ndtloc;

void publish_whole(const runtime::RosParameters& p, transport::Participant& participant,
                   const std::vector<std::string>& files, transport::Writer<sensor_msgs::msg::PointCloud2>& writer) {
  std::vector<Eigen::Vector3f> points;
  for (const auto& f : files) {
    // A PCD, or a tiled map's directory (Autoware's pointcloud_map_metadata.yaml and its tiles).
    const auto xyz = finite_points(io::read_map_cloud(f));
    points.insert(points.end(), xyz.begin(), xyz.end());
    std::fprintf(stderr, "pointcloud_map_loader: %s: %zu points\n", f.c_str(), xyz.size());
  }
  const double leaf = p.number("display_leaf", 0.0);
  if (leaf > 0) {
    VoxelGridOptions o;
    o.leaf = Eigen::Vector3d::Constant(leaf);
    points = voxel_grid(points, o);
  }
  const auto h = transport::header_now(p.text("frame_id", "map"));
  writer = participant.writer<sensor_msgs::msg::PointCloud2>(p.text("topic", "/map"), transport::Qos::latched());
  if (!writer.write(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(points), h)))
    throw std::runtime_error("could not publish the map");
  std::fprintf(stderr, "pointcloud_map_loader: published %zu points on %s (latched)\n", points.size(),
               p.text("topic", "/map").c_str());
}

void run(const runtime::RosParameters& p, transport::Participant& participant) {
  std::vector<std::string> files = p.paths("pcd_paths");
  if (files.empty() && !p.path("pcd_path").empty()) files.push_back(p.path("pcd_path"));
  if (files.empty()) throw std::runtime_error("no map: set pcd_paths (PCD files or tiled map directories) or pcd_path");
  const bool one_tiled_map = files.size() == 1 && io::is_tiled_map(files[0]);
  const bool partial = p.flag("enable_partial_load", one_tiled_map);
  if (partial && !one_tiled_map)
    throw std::runtime_error("enable_partial_load serves a tiled map: pcd_paths must be one directory with " +
                             std::string(io::kMapMetadataFile));

  std::optional<runtime::MapCellServer> services;
  if (partial) {
    runtime::MapServiceOptions o;
    o.partial_service = p.text("partial_service", o.partial_service);
    o.differential_service = p.text("differential_service", o.differential_service);
    o.frame_id = p.text("frame_id", "map");
    services.emplace(participant, io::read_map_metadata(files[0]), o);
    std::fprintf(stderr, "pointcloud_map_loader: serving %zu tiles on %s and %s\n", services->cells().size(),
                 o.partial_service.c_str(), o.differential_service.c_str());
  }
  transport::Writer<sensor_msgs::msg::PointCloud2> whole;
  if (p.flag("enable_whole_load", true)) publish_whole(p, participant, files, whole);
  ndtloc::runtime::spin();
  if (services) {
    const runtime::MapServiceStatistics s = services->statistics();
    std::fprintf(stderr, "pointcloud_map_loader: %llu map requests answered with %llu tiles (%llu unreadable, %llu refused)\n",
                 static_cast<unsigned long long>(s.requests), static_cast<unsigned long long>(s.cells_sent),
                 static_cast<unsigned long long>(s.unreadable), static_cast<unsigned long long>(s.refused));
  }
}

}  // namespace

int main(int argc, char** argv) {
  return ndtloc::runtime::node_main(argc, argv, "pointcloud_map_loader",
                                    "PCD map -> latched /map; a tiled map's tiles on Autoware's map services", run);
}
