// Writes the bundled demo map: build/bin/ndtloc_make_demo_map maps/demo/block.pcd
#include <cstdio>

#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.pcd\n", argv[0]);
    return 2;
  }
  const ndtloc::PointCloud cloud = ndtloc::testing::make_town_block_cloud();
  ndtloc::io::write_pcd(argv[1], cloud, ndtloc::io::PcdData::BinaryCompressed);
  std::printf("%s: %zu points\n", argv[1], cloud.size());
  return 0;
}
