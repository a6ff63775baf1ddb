// Tiled maps (Autoware's metadata), compiled maps (MAP.ndt) and the tile loader: a tiled map scores
// exactly like the whole map, and every bad input is refused with the file and the reason.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <condition_variable>
#include <iterator>
#include <mutex>

#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/compiled_map.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/runtime/tile_loader.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string bytes_of(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Equal to the bit: same keys, counts, means, covariances and inverses.
void expect_same_map(const NdtMap& a, const NdtMap& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const NdtVoxelRecord x = a.record(i), y = b.record(i);
    ASSERT_EQ(x.key, y.key) << i;
    ASSERT_EQ(x.count, y.count) << i;
    ASSERT_EQ(std::memcmp(x.mean.data(), y.mean.data(), sizeof(double) * 3), 0) << i;
    ASSERT_EQ(std::memcmp(x.covariance.data(), y.covariance.data(), sizeof(double) * 9), 0) << i;
    ASSERT_EQ(std::memcmp(x.inverse_covariance.data(), y.inverse_covariance.data(), sizeof(double) * 9), 0) << i;
  }
}

class MapTiles : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = testing::make_town_block_cloud();
    pcd_ = dir_.file("map.pcd");
    io::write_pcd(pcd_, map_, io::PcdData::Binary);
  }
  io::CompiledMapSettings settings() const {
    io::CompiledMapSettings s;
    s.tile_x = s.tile_y = 10;
    s.resolutions = {2.0, 1.0};
    return s;
  }
  testing::TempDir dir_;
  PointCloud map_;
  std::string pcd_;
};

TEST_F(MapTiles, TilesHoldTheirSquaresAndReadBackAsTheMap) {
  const io::TiledMapMetadata m = io::write_map_tiles(map_, 10, dir_.file("tiles"));
  ASSERT_GT(m.tiles.size(), 4u);
  EXPECT_TRUE(io::is_tiled_map(dir_.file("tiles")));
  const io::TiledMapMetadata back = io::read_map_metadata(dir_.file("tiles"));
  ASSERT_EQ(back.tiles.size(), m.tiles.size());
  std::size_t points = 0;
  for (const auto& t : back.tiles) {
    const auto p = finite_points(io::read_pcd(t.path));
    points += p.size();
    for (const auto& q : p) {
      ASSERT_GE(q.x(), t.ix * 10.0);
      ASSERT_LT(q.x(), (t.ix + 1) * 10.0);
      ASSERT_GE(q.y(), t.iy * 10.0);
      ASSERT_LT(q.y(), (t.iy + 1) * 10.0);
    }
  }
  EXPECT_EQ(points, finite_points(map_).size());
  // The directory is a map: the same NDT map as the file, to the bit (voxels do not straddle tiles).
  expect_same_map(NdtMap::build(finite_points(io::read_map_cloud(dir_.file("tiles")))), NdtMap::build(finite_points(map_)));
}

TEST_F(MapTiles, BadMetadataIsRefusedWithTheFileAndTheReason) {
  const std::string dir = dir_.file("bad");
  io::write_map_tiles(map_, 10, dir);
  const std::string meta = dir + "/pointcloud_map_metadata.yaml";
  const std::string good = bytes_of(meta);
  const auto with = [&](const std::string& text) {
    std::ofstream(meta) << text;
    return error_of([&] { io::read_map_metadata(dir); });
  };
  const std::string first = fs::path(io::read_map_metadata(dir).tiles[0].path).filename().string();
  EXPECT_NE(with(good + "gone.pcd: [500, 500]\n").find("gone.pcd, which does not exist"), std::string::npos);
  EXPECT_NE(with(good + "copy.pcd: [0, 0]\n").find(meta), std::string::npos);
  fs::copy_file(dir + "/" + first, dir + "/copy.pcd");
  std::ofstream(meta) << good;
  const auto t0 = io::read_map_metadata(dir).tiles[0];
  const std::string overlap =
      with(good + "copy.pcd: [" + std::to_string(t0.ix * 10) + ", " + std::to_string(t0.iy * 10) + "]\n");
  EXPECT_NE(overlap.find("overlap"), std::string::npos) << overlap;
  EXPECT_NE(with(good + "copy.pcd: [3, 0]\n").find("not a multiple of x_resolution"), std::string::npos);
  EXPECT_NE(with("y_resolution: 10\n" + first + ": [0, 0]\n").find("x_resolution is missing"), std::string::npos);
}

TEST_F(MapTiles, CompiledTilesAreTheWholeMapAtEveryLevel) {
  const io::CompiledMapSettings s = settings();
  io::write_map_tiles(map_, 10, dir_.file("tiles"));
  const std::uint64_t from_pcd = io::compile_map(pcd_, s, dir_.file("a.ndt"));
  const std::uint64_t from_dir = io::compile_map(dir_.file("tiles"), s, dir_.file("b.ndt"));
  EXPECT_EQ(from_pcd, finite_points(map_).size());
  EXPECT_EQ(from_dir, from_pcd);
  // The same tiles, the same bytes, whichever way in.
  EXPECT_EQ(bytes_of(dir_.file("a.ndt")), bytes_of(dir_.file("b.ndt")));
  const io::CompiledMap compiled(dir_.file("a.ndt"));
  EXPECT_EQ(compiled.settings(), s);
  const std::vector<NdtMap> levels = io::read_compiled_levels(compiled);
  const NdtPyramid whole = NdtPyramid::build(finite_points(map_), s.resolutions);
  ASSERT_EQ(levels.size(), 2u);
  for (std::size_t l = 0; l < 2; ++l) expect_same_map(levels[l], whole.levels[l]);
  // Compiled in three parts and merged: the file compiled at once, byte for byte.
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < 3; ++k) {
    parts.push_back(dir_.file("part" + std::to_string(k) + ".ndt"));
    io::compile_map(dir_.file("tiles"), s, parts.back(), k, 3);
  }
  io::merge_compiled_maps(parts, dir_.file("merged.ndt"));
  EXPECT_EQ(bytes_of(dir_.file("merged.ndt")), bytes_of(dir_.file("b.ndt")));
  // A part twice is a tile twice.
  const std::vector<std::string> twice = {parts[0], parts[0]};
  EXPECT_NE(error_of([&] { io::merge_compiled_maps(twice, dir_.file("m2.ndt")); }).find("given twice"), std::string::npos);
}

TEST_F(MapTiles, ARecordMapIsTheBuiltMapAndStaysInsideItsBound) {
  const NdtMap built = NdtMap::build(finite_points(map_));
  std::vector<NdtVoxelRecord> records;
  for (std::size_t i = built.size(); i-- > 0;) records.push_back(built.record(i));  // any order
  const NdtMap again = NdtMap::from_records(records, built.options());
  expect_same_map(again, built);
  EXPECT_LE(again.memory_bytes(), NdtMap::max_bytes(again.size()));
  records.push_back(records.front());
  EXPECT_NE(error_of([&] { NdtMap::from_records(records, built.options()); }).find("twice"), std::string::npos);
}

TEST_F(MapTiles, DamagedCompiledMapsAreRefusedWithTheReason) {
  const std::string ndt = dir_.file("m.ndt");
  io::compile_map(pcd_, settings(), ndt);
  const std::string good = bytes_of(ndt);
  const auto with = [&](const std::string& bytes) {
    std::ofstream(ndt, std::ios::binary) << bytes;
    return error_of([&] {
      const io::CompiledMap m(ndt);
      for (std::size_t i = 0; i < m.tiles().size(); ++i) m.read(i);
    });
  };
  EXPECT_EQ(with(good), "");
  std::string b = good;
  b[200] ^= 1;  // in the first tile's voxels
  EXPECT_NE(with(b).find("checksum is wrong"), std::string::npos);
  EXPECT_NE(with(b).find("tile ("), std::string::npos);
  b = good;
  b[8] = 2;  // the version
  EXPECT_NE(with(b).find("header's checksum"), std::string::npos);
  EXPECT_NE(with(good.substr(0, good.size() - 10)).find("truncated"), std::string::npos);
  EXPECT_NE(with("PCD file").find("not a compiled NDT map"), std::string::npos);
  b = good;
  b[good.size() - 20] ^= 1;  // in the index
  EXPECT_NE(with(b).find("index's checksum"), std::string::npos);
}

TEST_F(MapTiles, ACompiledMapOfAnotherVersionIsRefusedByItsVersion) {
  const std::string ndt = dir_.file("v.ndt");
  io::compile_map(pcd_, settings(), ndt);
  std::string b = bytes_of(ndt);
  b[8] = 2;
  // A version 2 file with a valid header checksum: refused for its version.
  std::uint32_t crc = 0;
  {
    // Recompute the header CRC as the writer does (CRC-32 of bytes 0..155).
    std::uint32_t c = 0xFFFFFFFFu;
    for (int i = 0; i < 156; ++i) {
      c ^= static_cast<unsigned char>(b[i]);
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    crc = ~c;
  }
  std::memcpy(&b[156], &crc, 4);
  std::ofstream(ndt, std::ios::binary) << b;
  const std::string e = error_of([&] { io::CompiledMap m(ndt); });
  EXPECT_NE(e.find("version 2, this ndtloc reads version 1"), std::string::npos) << e;
}

TEST_F(MapTiles, PlansTheNearestTilesWithinTheBudget) {
  io::compile_map(pcd_, settings(), dir_.file("p.ndt"));
  const io::CompiledMap m(dir_.file("p.ndt"));
  runtime::TileLoadOptions o;
  o.radius_m = 15;
  const Eigen::Vector2d here(5, 5);
  const runtime::TilePlan all = runtime::plan_tiles(m, here, here, o);
  ASSERT_GT(all.tiles.size(), 3u);
  EXPECT_EQ(all.tiles.size(), all.in_reach);
  // Nearest first: the tile under the car leads.
  EXPECT_EQ(all.tiles.front(), static_cast<std::size_t>(m.find(0, 0)));
  // Half the bytes: fewer tiles, within the budget, the nearest kept.
  o.max_memory_mb = 1;
  while (runtime::plan_tiles(m, here, here, o).tiles.size() == all.tiles.size()) o.radius_m *= 1.5;
  const runtime::TilePlan part = runtime::plan_tiles(m, here, here, o);
  EXPECT_LE(part.bytes, std::size_t{1} << 20);
  EXPECT_LT(part.tiles.size(), part.in_reach);
  // Ahead: a car going east reaches tiles east of the radius around it.
  o.max_memory_mb = 0, o.radius_m = 5;
  const runtime::TilePlan ahead = runtime::plan_tiles(m, here, here + Eigen::Vector2d(30, 0), o);
  EXPECT_GT(ahead.tiles.size(), runtime::plan_tiles(m, here, here, o).tiles.size());
}

TEST_F(MapTiles, TheLoaderHandsOverSetsAndLeavesADamagedTileOut) {
  const std::string ndt = dir_.file("l.ndt");
  io::compile_map(pcd_, settings(), ndt);
  auto compiled = std::make_shared<const io::CompiledMap>(ndt);
  runtime::TileLoadOptions o;
  o.radius_m = 1000;  // everything
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<runtime::TileSet> got;
  runtime::TileLoader loader(compiled, o, [&](runtime::TileSet s) {
    std::lock_guard lock(mutex);
    got.push_back(std::move(s));
    cv.notify_all();
  });
  const runtime::TileSet first = loader.load_now({0, 0});
  EXPECT_EQ(first.tiles.size(), compiled->tiles().size());
  expect_same_map(first.maps.finest(), io::read_compiled_levels(*compiled).back());
  loader.update({5, 0}, {0, 0});  // not far enough: nothing
  loader.update({50, 0}, {0, 0});
  {
    std::unique_lock lock(mutex);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(20), [&] { return !got.empty(); }));
  }
  EXPECT_EQ(loader.statistics().sets, 2u);
  EXPECT_EQ(loader.statistics().tiles_read, compiled->tiles().size());  // a tile's checksum is checked once

  // One tile's block damaged: the set is the others.
  std::string b = bytes_of(ndt);
  b[compiled->tiles()[1].offset + 3] ^= 1;
  const std::string hurt = dir_.file("hurt.ndt");
  std::ofstream(hurt, std::ios::binary) << b;
  runtime::TileLoader l2(std::make_shared<const io::CompiledMap>(hurt), o, [](runtime::TileSet) {});
  const runtime::TileSet s2 = l2.load_now({0, 0});
  EXPECT_EQ(s2.tiles.size(), compiled->tiles().size() - 1);
  ASSERT_EQ(l2.statistics().errors.size(), 1u);
  EXPECT_NE(l2.statistics().errors[0].find(hurt), std::string::npos);
  EXPECT_NE(l2.statistics().errors[0].find("checksum"), std::string::npos);
}

}  // namespace
}  // namespace ndtloc
