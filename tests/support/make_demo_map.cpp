// Writes the bundled demo map and scan: build/bin/ndtloc_make_demo_map maps/demo
#include <cstdio>
#include <string>

#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const ndtloc::PointCloud map = ndtloc::testing::make_town_block_cloud();
  ndtloc::io::write_pcd(dir + "/block.pcd", map, ndtloc::io::PcdData::BinaryCompressed);
  const ndtloc::PointCloud scan = ndtloc::testing::make_town_block_scan();
  ndtloc::io::write_pcd(dir + "/scan.pcd", scan, ndtloc::io::PcdData::BinaryCompressed);
  std::printf("%s/block.pcd: %zu points, %s/scan.pcd: %zu points\n", dir.c_str(), map.size(), dir.c_str(), scan.size());
  return 0;
}
