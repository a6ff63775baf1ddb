#include "ndtloc/runtime/map_service.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/services.hpp"

namespace ndtloc::runtime {

using PartialRequest = autoware_map_msgs::srv::GetPartialPointCloudMap_Request;
using PartialResponse = autoware_map_msgs::srv::GetPartialPointCloudMap_Response;
using DifferentialRequest = autoware_map_msgs::srv::GetDifferentialPointCloudMap_Request;
using DifferentialResponse = autoware_map_msgs::srv::GetDifferentialPointCloudMap_Response;
using CellMessage = autoware_map_msgs::msg::PointCloudMapCellWithID;

std::vector<MapCell> map_cells(const io::TiledMapMetadata& metadata) {
  std::vector<MapCell> cells;
  cells.reserve(metadata.tiles.size());
  for (const auto& t : metadata.tiles) {
    MapCell c;
    c.id = std::filesystem::path(t.path).filename().string();
    c.path = t.path;
    c.min_x = static_cast<double>(t.ix) * metadata.x_resolution;
    c.min_y = static_cast<double>(t.iy) * metadata.y_resolution;
    c.max_x = c.min_x + metadata.x_resolution;
    c.max_y = c.min_y + metadata.y_resolution;
    cells.push_back(std::move(c));
  }
  return cells;
}

bool cell_in_area(const MapCell& cell, double center_x, double center_y, double radius) {
  // The square's point nearest the centre is within the radius.
  const double dx = center_x - std::clamp(center_x, cell.min_x, cell.max_x);
  const double dy = center_y - std::clamp(center_y, cell.min_y, cell.max_y);
  return dx * dx + dy * dy <= radius * radius;
}

DifferentialAnswer differential_answer(const std::vector<MapCell>& cells, double center_x, double center_y,
                                       double radius, const std::vector<std::string>& cached) {
  const std::set<std::string> held(cached.begin(), cached.end());
  std::set<std::string> keep;
  DifferentialAnswer a;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!cell_in_area(cells[i], center_x, center_y, radius)) continue;
    if (held.count(cells[i].id))
      keep.insert(cells[i].id);
    else
      a.add.push_back(i);
  }
  for (const auto& id : held)
    if (!keep.count(id)) a.remove.push_back(id);
  return a;
}

// ---------------------------------------------------------------------------------------------

struct MapCellServer::Impl {
  std::vector<MapCell> cells;
  MapServiceOptions options;
  mutable std::mutex mutex;
  MapServiceStatistics stats;
  std::unique_ptr<transport::ServiceServer<PartialRequest, PartialResponse>> partial;
  std::unique_ptr<transport::ServiceServer<DifferentialRequest, DifferentialResponse>> differential;

  std_msgs::msg::Header header() const {
    return transport::header_now(options.frame_id);
  }

  // The cells at `indices` as messages; one that does not read is left out and logged.
  std::vector<CellMessage> read_cells(const std::vector<std::size_t>& indices, const std_msgs::msg::Header& h) {
    std::vector<CellMessage> out;
    out.reserve(indices.size());
    std::uint64_t unreadable = 0;
    for (const std::size_t i : indices) {
      const MapCell& c = cells[i];
      try {
        const auto points = finite_points(io::read_pcd(c.path));
        CellMessage m;
        m.cell_id(c.id);
        m.pointcloud(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(points), h));
        m.metadata().min_x(static_cast<float>(c.min_x));
        m.metadata().min_y(static_cast<float>(c.min_y));
        m.metadata().max_x(static_cast<float>(c.max_x));
        m.metadata().max_y(static_cast<float>(c.max_y));
        out.push_back(std::move(m));
      } catch (const std::exception& e) {
        ++unreadable;
        std::fprintf(stderr, "map service: cell %s left out: %s\n", c.id.c_str(), e.what());
      }
    }
    std::lock_guard lock(mutex);
    ++stats.requests;
    stats.cells_sent += out.size();
    stats.unreadable += unreadable;
    return out;
  }
};

MapCellServer::MapCellServer(transport::Participant& participant, io::TiledMapMetadata map, MapServiceOptions options)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.cells = map_cells(map);
  m.options = std::move(options);
  if (!m.options.partial_service.empty())
    m.partial = std::make_unique<transport::ServiceServer<PartialRequest, PartialResponse>>(
        participant, m.options.partial_service, [&m](const PartialRequest& q, PartialResponse& r) {
          const auto& a = q.area();
          std::vector<std::size_t> in;
          for (std::size_t i = 0; i < m.cells.size(); ++i)
            if (cell_in_area(m.cells[i], a.center_x(), a.center_y(), a.radius())) in.push_back(i);
          r.header(m.header());
          r.new_pointcloud_with_ids(m.read_cells(in, r.header()));
        });
  if (!m.options.differential_service.empty())
    m.differential = std::make_unique<transport::ServiceServer<DifferentialRequest, DifferentialResponse>>(
        participant, m.options.differential_service, [&m](const DifferentialRequest& q, DifferentialResponse& r) {
          const auto& a = q.area();
          DifferentialAnswer d = differential_answer(m.cells, a.center_x(), a.center_y(), a.radius(), q.cached_ids());
          r.header(m.header());
          r.new_pointcloud_with_ids(m.read_cells(d.add, r.header()));
          r.ids_to_remove(std::move(d.remove));
        });
}

MapCellServer::~MapCellServer() = default;

MapServiceStatistics MapCellServer::statistics() const {
  std::lock_guard lock(impl_->mutex);
  MapServiceStatistics s = impl_->stats;
  if (impl_->partial) s.refused += impl_->partial->refused();
  if (impl_->differential) s.refused += impl_->differential->refused();
  return s;
}

const std::vector<MapCell>& MapCellServer::cells() const { return impl_->cells; }

// ---------------------------------------------------------------------------------------------

struct DifferentialMapClient::Impl {
  DynamicMapOptions options;
  std::function<void(PointCloud)> deliver;
  transport::ServiceClient<DifferentialRequest, DifferentialResponse> client;
  std::map<std::string, std::vector<Eigen::Vector3f>> cells;  // held, by id (the client's thread alone)

  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  std::optional<Eigen::Vector2d> here;     // the latest position given
  std::uint64_t asked = 0, done = 0;       // positions that needed a request, and those answered or failed
  bool stop = false;
  DynamicMapStatistics stats;
  std::thread worker;

  Impl(transport::Participant& p, DynamicMapOptions o, std::function<void(PointCloud)> d)
      : options(std::move(o)), deliver(std::move(d)), client(p, options.service) {}

  bool stopping() const {
    std::lock_guard lock(mutex);
    return stop;
  }
  bool needs_request(const Eigen::Vector2d& at) const {
    return !stats.center || (at - *stats.center).norm() >= options.update_distance_m;
  }

  void run() {
    for (;;) {
      Eigen::Vector2d at;
      std::uint64_t ticket = 0;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return stop || asked > done; });
        if (stop) return;
        at = *here;
        ticket = asked;
        ++stats.requests;
      }
      const bool ok = request(at);
      std::unique_lock lock(mutex);
      done = ticket;
      if (!ok) {
        ++stats.failed;
        changed.notify_all();
        // Asked again after a pause (a server that is not up yet).
        if (changed.wait_for(lock, std::chrono::seconds(1), [&] { return stop; })) return;
      }
      // A position given while the request ran (update() does not ask while one runs).
      if (needs_request(*here)) ++asked;
      changed.notify_all();
    }
  }

  bool request(const Eigen::Vector2d& at) {
    DifferentialRequest q;
    q.area().center_x(static_cast<float>(at.x()));
    q.area().center_y(static_cast<float>(at.y()));
    q.area().radius(static_cast<float>(options.radius_m));
    for (const auto& [id, points] : cells) q.cached_ids().push_back(id);
    const auto asked_at = std::chrono::steady_clock::now();
    const auto timeout = std::chrono::milliseconds(static_cast<long long>(options.timeout_s * 1000));
    for (const auto until = std::chrono::steady_clock::now() + timeout; !client.ready();) {
      if (stopping() || std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const auto r = client.call(q, timeout);
    if (!r) return false;
    std::uint64_t added = 0, removed = 0, rejected = 0;
    for (const auto& id : r->ids_to_remove()) removed += cells.erase(id);
    for (const auto& c : r->new_pointcloud_with_ids()) {
      std::string error;
      const auto cloud = transport::to_point_cloud(c.pointcloud(), error);
      if (!cloud) {
        ++rejected;
        std::fprintf(stderr, "map client: cell %s left out: %s\n", c.cell_id().c_str(), error.c_str());
        continue;
      }
      cells[c.cell_id()] = finite_points(*cloud);
      ++added;
    }
    std::size_t total = 0;
    for (const auto& [id, points] : cells) total += points.size();
    {  // Counted before the cells are handed over: what a receiver of them reads adds up.
      std::lock_guard lock(mutex);
      ++stats.answered;
      stats.cells_added += added;
      stats.cells_removed += removed;
      stats.cells_rejected += rejected;
      stats.cells_held = cells.size();
      stats.points_held = total;
      stats.center = at;
      stats.max_request_ms = std::max(stats.max_request_ms, std::chrono::duration<double, std::milli>(
                                                                std::chrono::steady_clock::now() - asked_at).count());
    }
    if (added > 0 || removed > 0) {
      std::vector<Eigen::Vector3f> all;
      all.reserve(total);
      for (const auto& [id, points] : cells) all.insert(all.end(), points.begin(), points.end());
      deliver(xyz_cloud(all));
    }
    return true;
  }
};

DifferentialMapClient::DifferentialMapClient(transport::Participant& participant, DynamicMapOptions options,
                                             std::function<void(PointCloud)> deliver)
    : impl_(std::make_unique<Impl>(participant, std::move(options), std::move(deliver))) {
  if (!(impl_->options.radius_m > 0) || !(impl_->options.update_distance_m >= 0) || !(impl_->options.timeout_s > 0))
    throw std::invalid_argument("dynamic map loading: radius_m and timeout_s must be positive, update_distance_m not negative");
  impl_->worker = std::thread([this] { impl_->run(); });
}

DifferentialMapClient::~DifferentialMapClient() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->client.cancel();
  impl_->changed.notify_all();
  impl_->worker.join();
}

void DifferentialMapClient::update(const Eigen::Vector2d& here) {
  auto& m = *impl_;
  {
    std::lock_guard lock(m.mutex);
    m.here = here;
    // One request at a time: a position that comes while one runs is looked at when it ends.
    if (m.asked > m.done || !m.needs_request(here)) return;
    ++m.asked;
  }
  m.changed.notify_all();
}

DynamicMapStatistics DifferentialMapClient::statistics() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

bool DifferentialMapClient::wait(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  return impl_->changed.wait_for(lock, timeout, [&] { return impl_->done >= impl_->asked; });
}

}  // namespace ndtloc::runtime
