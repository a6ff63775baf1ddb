// pointcloud_map_loader: loads a PCD map (or several, or a tiled map's directory) and publishes it once, latched, on /map
// (sensor_msgs/PointCloud2, frame `map`), optionally downsampled for display. Runs until stopped so
// late subscribers get the map.
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/runtime/node_main.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"

namespace {

void run(const ndtloc::runtime::RosParameters& p, ndtloc::transport::Participant& participant) {
  using namespace ndtloc;
  std::vector<std::string> files = p.paths("pcd_paths");
  if (files.empty() && !p.path("pcd_path").empty()) files.push_back(p.path("pcd_path"));
  if (files.empty()) throw std::runtime_error("no map: set pcd_paths (PCD files or tiled map directories) or pcd_path");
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
  std_msgs::msg::Header h;
  h.frame_id(p.text("frame_id", "map"));
  h.stamp(transport::to_time(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count()));
  auto writer = participant.writer<sensor_msgs::msg::PointCloud2>(p.text("topic", "/map"), transport::Qos::latched());
  if (!writer.write(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(points), h)))
    throw std::runtime_error("could not publish the map");
  std::fprintf(stderr, "pointcloud_map_loader: published %zu points on %s (latched)\n", points.size(),
               p.text("topic", "/map").c_str());
  ndtloc::runtime::spin();
}

}  // namespace

int main(int argc, char** argv) {
  return ndtloc::runtime::node_main(argc, argv, "pointcloud_map_loader", "PCD map -> latched /map", run);
}
