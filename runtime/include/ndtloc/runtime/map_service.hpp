// Autoware's map loading as ROS 2 services (autoware_map_msgs GetPartialPointCloudMap and
// GetDifferentialPointCloudMap), both ends: the server that pointcloud_map_loader runs over a tiled
// map, answering with the cells a disk reaches, and the differential client that ndt_scanmatcher
// runs to hold the cells around the vehicle (ours or Autoware's map loader alike).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

// One cell of a tiled map as the services name it.
struct MapCell {
  std::string id;    // cell_id on the wire: the tile's file name in the metadata
  std::string path;  // its PCD
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
};
std::vector<MapCell> map_cells(const io::TiledMapMetadata& metadata);

// Whether a cell's square and the disk of an AreaInfo overlap (touching counts).
bool cell_in_area(const MapCell& cell, double center_x, double center_y, double radius);

// What a client holding `cached` cells gets for a disk: the cells within it it does not hold
// (indices into `cells`, in map order) and the ids it holds that are not within it (or unknown).
struct DifferentialAnswer {
  std::vector<std::size_t> add;
  std::vector<std::string> remove;
};
DifferentialAnswer differential_answer(const std::vector<MapCell>& cells, double center_x, double center_y,
                                       double radius, const std::vector<std::string>& cached);

struct MapServiceOptions {
  std::string partial_service = "/map/get_partial_pointcloud_map";            // "" = not served
  std::string differential_service = "/map/get_differential_pointcloud_map";  // "" = not served
  std::string frame_id = "map";
};

struct MapServiceStatistics {
  std::uint64_t requests = 0, cells_sent = 0, unreadable = 0 /* cells whose PCD did not read: left out, logged */;
  std::uint64_t refused = 0;  // requests not answered (too many waiting, or the reply could not be sent)
};

// Serves a tiled map's cells: each answer reads the cells it sends from their PCDs (nothing kept
// between requests) as float x, y, z PointCloud2s in `frame_id`. A cell that does not read is left
// out of the answer and logged with its file and the reason; the server keeps serving.
class MapCellServer {
 public:
  MapCellServer(transport::Participant& participant, io::TiledMapMetadata map, MapServiceOptions options = {});
  ~MapCellServer();
  MapCellServer(const MapCellServer&) = delete;
  MapCellServer& operator=(const MapCellServer&) = delete;
  MapServiceStatistics statistics() const;
  const std::vector<MapCell>& cells() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DynamicMapOptions {
  std::string service = "/map/get_differential_pointcloud_map";
  double radius_m = 150;           // the disk asked for around the vehicle (Autoware's map_radius)
  double update_distance_m = 20;   // asked again once the vehicle moved this far from the last disk's centre
  double timeout_s = 10;           // an answer not in within this is a failed request, asked again
};

struct DynamicMapStatistics {
  std::uint64_t requests = 0, answered = 0, failed = 0;
  std::uint64_t cells_added = 0, cells_removed = 0, cells_rejected = 0 /* a cell whose cloud does not read */;
  std::size_t cells_held = 0, points_held = 0;
  double max_request_ms = 0;              // the slowest answered request, from asking to the cells held
  std::optional<Eigen::Vector2d> center;  // of the last disk answered
};

// Holds the cells of a differential map server around the vehicle. The vehicle's position comes in
// through update() from any thread, never waiting; the requests run on the client's own thread and
// each change of the held cells is handed to `deliver` (on that thread) as the union of their points.
class DifferentialMapClient {
 public:
  DifferentialMapClient(transport::Participant& participant, DynamicMapOptions options,
                        std::function<void(PointCloud)> deliver);
  ~DifferentialMapClient();
  DifferentialMapClient(const DifferentialMapClient&) = delete;
  DifferentialMapClient& operator=(const DifferentialMapClient&) = delete;

  void update(const Eigen::Vector2d& here);
  DynamicMapStatistics statistics() const;
  // Until the cells for the last position given are held (or the request failed); false on timeout.
  bool wait(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::runtime
