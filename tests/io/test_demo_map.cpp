// The bundled demo map is what its generator makes, bit for bit, so it can be rebuilt and reviewed.
#include <gtest/gtest.h>

#include <cstring>

#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

TEST(DemoMap, BundledFileMatchesItsGenerator) {
  const std::string path = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/block.pcd";
  io::PcdHeader h;
  const PointCloud bundled = io::read_pcd(path, {}, &h);
  const PointCloud generated = testing::make_town_block_cloud();
  EXPECT_EQ(h.data, io::PcdData::BinaryCompressed);
  ASSERT_EQ(bundled.fields(), generated.fields());
  ASSERT_EQ(bundled.size(), generated.size());
  for (std::size_t f = 0; f < bundled.fields().size(); ++f)
    EXPECT_EQ(std::memcmp(bundled.column_bytes(f).data(), generated.column_bytes(f).data(),
                          bundled.column_bytes(f).size()),
              0)
        << bundled.fields()[f].name;
  EXPECT_EQ(count_non_finite(bundled), 0u);
}

}  // namespace
}  // namespace ndtloc
