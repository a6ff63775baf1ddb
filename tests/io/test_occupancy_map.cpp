// Occupancy maps in the map_server format (YAML + PGM): read as nav2's map_io reads them, written and
// read back, malformed ones refused naming the file and what is wrong; and the 2-D map's points from
// an occupancy map or a slice of a 3-D PCD.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/occupancy_map.hpp"
#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using testing::refusal;

void write_file(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

const char* kYaml = "image: room.pgm\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

TEST(OccupancyMap, APgmIsReadAsNav2ReadsIt) {
  testing::TempDir dir;
  // 3 x 2, top row first: black (occupied), white (free), 205 (unknown) / white, black, white.
  write_file(dir.file("room.pgm"), std::string("P5\n# a comment\n3 2\n255\n") + std::string("\x00\xff\xcd\xff\x00\xff", 6));
  write_file(dir.file("room.yaml"), kYaml);
  const io::OccupancyMap m = io::read_occupancy_map(dir.file("room.yaml"));
  EXPECT_EQ(m.grid.width, 3);
  EXPECT_EQ(m.grid.height, 2);
  EXPECT_DOUBLE_EQ(m.grid.resolution, 0.1);
  // Row 0 is the image's bottom row.
  EXPECT_EQ(m.grid.at(0, 1), 100);
  EXPECT_EQ(m.grid.at(1, 1), 0);
  EXPECT_EQ(m.grid.at(2, 1), -1);
  EXPECT_EQ(m.grid.at(0, 0), 0);
  EXPECT_EQ(m.grid.at(1, 0), 100);
  // Occupied cells next to a free one, at their centres from the origin.
  const auto points = occupied_surface_points(m.grid);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_NEAR(points[0].x(), -1.0 + 0.15, 1e-6);  // (1, 0)
  EXPECT_NEAR(points[0].y(), 2.0 + 0.05, 1e-6);
  EXPECT_NEAR(points[1].x(), -1.0 + 0.05, 1e-6);  // (0, 1)
  EXPECT_NEAR(points[1].y(), 2.0 + 0.15, 1e-6);

  // negate: white is occupied. P2 (text), 16 bits of maxval 1000.
  write_file(dir.file("text.pgm"), "P2\n3 2\n1000\n0 1000 0\n1000 0 1000\n");
  write_file(dir.file("text.yaml"), "image: text.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 1\n");
  const io::OccupancyMap n = io::read_occupancy_map(dir.file("text.yaml"));
  EXPECT_EQ(n.grid.at(1, 1), 100);
  EXPECT_EQ(n.grid.at(0, 1), 0);
  EXPECT_EQ(n.grid.at(0, 0), 100);
}

TEST(OccupancyMap, ARotatedOriginTurnsThePoints) {
  testing::TempDir dir;
  write_file(dir.file("one.pgm"), std::string("P5 2 1 255 ") + std::string("\x00\xff", 2));
  write_file(dir.file("one.yaml"), "image: one.pgm\nresolution: 1.0\norigin: [10, 0, 1.5707963267948966]\n");
  const auto points = occupied_surface_points(io::read_occupancy_map(dir.file("one.yaml")).grid);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_NEAR(points[0].x(), 10 - 0.5, 1e-6);  // (0.5, 0.5) turned a quarter
  EXPECT_NEAR(points[0].y(), 0.5, 1e-6);
}

TEST(OccupancyMap, WrittenAndReadBackCellForCell) {
  testing::TempDir dir;
  io::OccupancyMap m;
  m.grid.resolution = 0.05;
  m.grid.origin = {-3.5, 1.25};
  m.grid.yaw = 0.1;
  m.grid.width = 40, m.grid.height = 30;
  m.grid.cells.assign(1200, 0);
  for (int i = 0; i < 1200; i += 7) m.grid.cells[static_cast<std::size_t>(i)] = 100;
  for (int i = 3; i < 1200; i += 11) m.grid.cells[static_cast<std::size_t>(i)] = -1;
  io::write_occupancy_map(dir.file("saved.yaml"), m);
  const io::OccupancyMap r = io::read_occupancy_map(dir.file("saved.yaml"));
  EXPECT_EQ(r.image, "saved.pgm");
  EXPECT_EQ(r.grid.width, 40);
  EXPECT_EQ(r.grid.height, 30);
  EXPECT_EQ(r.grid.origin, m.grid.origin);
  EXPECT_EQ(r.grid.yaw, m.grid.yaw);
  EXPECT_EQ(r.grid.resolution, m.grid.resolution);
  EXPECT_EQ(r.grid.cells, m.grid.cells);
}

TEST(OccupancyMap, MalformedMapsAreRefusedNamingTheFileAndTheFault) {
  testing::TempDir dir;
  auto has = [](const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; };
  const std::string yaml = dir.file("m.yaml");
  auto read = [&] { (void)io::read_occupancy_map(yaml); };
  write_file(dir.file("room.pgm"), std::string("P5\n3 2\n255\n") + std::string(6, '\xff'));

  write_file(yaml, "resolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), yaml + ": image is missing")) << refusal(read);
  write_file(yaml, "image: room.pgm\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "resolution is missing")) << refusal(read);
  write_file(yaml, "image: room.pgm\nresolution: 0.1\norigin: [0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "origin is not [x, y, yaw]")) << refusal(read);
  write_file(yaml, "image: room.pgm\nresolution: -1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "resolution must be positive")) << refusal(read);
  write_file(yaml, "image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 65\n");
  EXPECT_TRUE(has(refusal(read), "fractions")) << refusal(read);
  write_file(yaml, "image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n");
  EXPECT_TRUE(has(refusal(read), "mode fancy")) << refusal(read);
  write_file(yaml, "image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: maybe\n");
  EXPECT_TRUE(has(refusal(read), "negate is maybe")) << refusal(read);
  write_file(yaml, "image: [1, 2\n");
  EXPECT_TRUE(has(refusal(read), yaml)) << refusal(read);

  write_file(yaml, "image: gone.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "gone.pgm: cannot open")) << refusal(read);
  write_file(dir.file("map.png"), "\x89PNG\r\n");
  write_file(yaml, "image: map.png\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "map.png: not a PGM")) << refusal(read);
  write_file(dir.file("short.pgm"), std::string("P5\n30 20\n255\n") + std::string(100, '\xff'));
  write_file(yaml, "image: short.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "short.pgm: the PGM is truncated: 600 pixels")) << refusal(read);
  write_file(dir.file("cut.pgm"), "P5\n30");
  write_file(yaml, "image: cut.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "header is cut short")) << refusal(read);
  write_file(dir.file("huge.pgm"), "P5\n999999999 999999999\n255\n");
  write_file(yaml, "image: huge.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "a PGM of 999999999 x 999999999 pixels")) << refusal(read);
  write_file(dir.file("over.pgm"), "P2\n2 1\n10\n3 11\n");
  write_file(yaml, "image: over.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_TRUE(has(refusal(read), "above the maxval")) << refusal(read);
}

TEST(OccupancyMap, A3dMapIsSlicedForThe2dMap) {
  testing::TempDir dir;
  const std::vector<Eigen::Vector3f> map{{1, 2, 0.1f}, {3, 4, 0.5f}, {5, 6, 2.0f}, {NAN, 0, 0.5f}};
  io::write_pcd(dir.file("map.pcd"), xyz_cloud(map), io::PcdData::Binary);
  const auto points = io::read_planar_map_points(dir.file("map.pcd"), 0.2, 1.0);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0], Eigen::Vector2f(3, 4));
  EXPECT_NE(refusal([&] { (void)io::read_planar_map_points(dir.file("map.pcd"), 5, 6); }).find("no point with"), std::string::npos);
}

}  // namespace
}  // namespace ndtloc
