// Autoware's map-loading services over a tiled map: which cells a disk reaches, the loader's server
// and the scan matcher's differential client through DDS, and a tile that does not read.
#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "../transport/dds_test_support.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/runtime/map_service.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/services.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;
using testing::loopback;

TEST(MapService, ACellIsInAnAreaWhenItsSquareMeetsTheDisk) {
  runtime::MapCell c;
  c.min_x = 0, c.min_y = 0, c.max_x = 20, c.max_y = 20;
  EXPECT_TRUE(runtime::cell_in_area(c, 10, 10, 1));    // centre inside
  EXPECT_TRUE(runtime::cell_in_area(c, -5, 10, 5));    // touching an edge
  EXPECT_FALSE(runtime::cell_in_area(c, -5, 10, 4.9));
  EXPECT_TRUE(runtime::cell_in_area(c, 23, 24, 5));    // a corner within 5 (3-4-5)
  EXPECT_FALSE(runtime::cell_in_area(c, 23, 24, 4.9));

  std::vector<runtime::MapCell> cells(3, c);
  cells[0].id = "a", cells[1].id = "b", cells[2].id = "c";
  cells[2].min_x = 100, cells[2].max_x = 120;
  const auto d = runtime::differential_answer(cells, 10, 10, 5, {"b", "c", "gone"});
  EXPECT_EQ(d.add, (std::vector<std::size_t>{0}));
  EXPECT_EQ(d.remove, (std::vector<std::string>{"c", "gone"}));
}

// The clouds a client delivered, last first.
struct Delivered {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::size_t> sizes;
  std::function<void(PointCloud)> callback() {
    return [this](PointCloud c) {
      std::lock_guard lock(mutex);
      sizes.push_back(c.size());
      cv.notify_all();
    };
  }
  bool wait(std::size_t n) {
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, 20s, [&] { return sizes.size() >= n; });
  }
};

class MapServiceDds : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = testing::make_town_block_cloud();
    metadata_ = io::write_map_tiles(map_, 10, dir_.file("tiles"));
    cells_ = runtime::map_cells(metadata_);
    const Bounds b = finite_bounds(map_);
    center_ = {(b.min[0] + b.max[0]) / 2, (b.min[1] + b.max[1]) / 2};
  }
  // Points in the cells a disk reaches.
  std::size_t points_within(const Eigen::Vector2d& c, double radius) const {
    std::size_t n = 0;
    for (const auto& cell : cells_)
      if (runtime::cell_in_area(cell, c.x(), c.y(), radius)) n += finite_points(io::read_pcd(cell.path)).size();
    return n;
  }
  // pointcloud_map_loader serving the tiles, and ndt_scanmatcher's client of its differential service.
  struct LoaderAndMatcher {
    LoaderAndMatcher(const io::TiledMapMetadata& tiles, const runtime::DynamicMapOptions& o)
        : server(loader, tiles), client(matcher, o, delivered.callback()) {}
    transport::Participant loader{loopback("pointcloud_map_loader")}, matcher{loopback("ndt_scanmatcher")};
    runtime::MapCellServer server;
    Delivered delivered;
    runtime::DifferentialMapClient client;
  };
  testing::TempDir dir_;
  PointCloud map_;
  io::TiledMapMetadata metadata_;
  std::vector<runtime::MapCell> cells_;
  Eigen::Vector2d center_;
};

TEST_F(MapServiceDds, TheDifferentialClientHoldsTheCellsAroundTheVehicle) {
  runtime::DynamicMapOptions o;
  o.radius_m = 12;
  o.update_distance_m = 5;
  LoaderAndMatcher nodes(metadata_, o);
  auto& client = nodes.client;
  auto& delivered = nodes.delivered;
  auto& server = nodes.server;

  client.update(center_);
  ASSERT_TRUE(delivered.wait(1));
  ASSERT_TRUE(client.wait(10s));
  EXPECT_EQ(delivered.sizes.back(), points_within(center_, 12));
  const auto first = client.statistics();
  EXPECT_EQ(first.answered, 1u);
  EXPECT_GT(first.cells_held, 0u);
  EXPECT_EQ(first.cells_removed, 0u);

  client.update(center_ + Eigen::Vector2d(2, 0));  // within the update distance: nothing asked
  ASSERT_TRUE(client.wait(10s));
  EXPECT_EQ(client.statistics().requests, 1u);

  const Eigen::Vector2d moved = center_ + Eigen::Vector2d(20, 0);
  client.update(moved);
  ASSERT_TRUE(delivered.wait(2));
  ASSERT_TRUE(client.wait(10s));
  EXPECT_EQ(delivered.sizes.back(), points_within(moved, 12));
  const auto second = client.statistics();
  EXPECT_EQ(second.answered, 2u);
  EXPECT_GT(second.cells_removed, 0u);
  EXPECT_EQ(second.points_held, delivered.sizes.back());
  // Only the new cells were sent the second time.
  EXPECT_EQ(server.statistics().cells_sent, second.cells_added);
  EXPECT_LT(second.cells_added, first.cells_added + second.cells_held);
}

TEST_F(MapServiceDds, ThePartialServiceSendsEveryCellTheDiskReaches) {
  transport::Participant loader(loopback("pointcloud_map_loader")), user(loopback("user"));
  runtime::MapServiceOptions so;
  so.differential_service = "";
  runtime::MapCellServer server(loader, metadata_, so);
  transport::ServiceClient<autoware_map_msgs::srv::GetPartialPointCloudMap_Request,
                           autoware_map_msgs::srv::GetPartialPointCloudMap_Response>
      client(user, "/map/get_partial_pointcloud_map");
  ASSERT_TRUE(client.wait_for_service(10s));
  autoware_map_msgs::srv::GetPartialPointCloudMap_Request q;
  q.area().center_x(static_cast<float>(center_.x()));
  q.area().center_y(static_cast<float>(center_.y()));
  q.area().radius(1e4f);
  const auto r = client.call(q, 20s);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->header().frame_id(), "map");
  ASSERT_EQ(r->new_pointcloud_with_ids().size(), cells_.size());
  std::size_t points = 0;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const auto& c = r->new_pointcloud_with_ids()[i];
    EXPECT_EQ(c.cell_id(), cells_[i].id);
    EXPECT_FLOAT_EQ(c.metadata().min_x(), static_cast<float>(cells_[i].min_x));
    EXPECT_FLOAT_EQ(c.metadata().max_y(), static_cast<float>(cells_[i].max_y));
    points += c.pointcloud().width() * c.pointcloud().height();
  }
  EXPECT_EQ(points, finite_points(map_).size());
}

TEST_F(MapServiceDds, ACellThatDoesNotReadIsLeftOutAndTheRestServed) {
  std::ofstream(cells_[0].path, std::ios::trunc) << "not a pcd";
  runtime::DynamicMapOptions o;
  o.radius_m = 1e4;
  LoaderAndMatcher nodes(metadata_, o);
  nodes.client.update(center_);
  ASSERT_TRUE(nodes.delivered.wait(1));
  ASSERT_TRUE(nodes.client.wait(10s));
  EXPECT_EQ(nodes.server.statistics().unreadable, 1u);
  EXPECT_EQ(nodes.client.statistics().cells_held, cells_.size() - 1);
}

TEST(MapService, ANoServerRequestFailsAndIsAskedAgain) {
  transport::Participant matcher(loopback("ndt_scanmatcher"));
  runtime::DynamicMapOptions o;
  o.service = "/nobody/serves/this";
  o.timeout_s = 0.2;
  runtime::DifferentialMapClient client(matcher, o, [](PointCloud) { ADD_FAILURE() << "nothing to deliver"; });
  client.update({0, 0});
  std::this_thread::sleep_for(2s);
  const auto s = client.statistics();
  EXPECT_GE(s.failed, 2u);
  EXPECT_EQ(s.answered, 0u);
  EXPECT_THROW(runtime::DifferentialMapClient(matcher, runtime::DynamicMapOptions{"/x", -1}, [](PointCloud) {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace ndtloc
