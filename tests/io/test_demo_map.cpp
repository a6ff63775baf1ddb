// The bundled demo map is what its generator makes, bit for bit, so it can be rebuilt and reviewed.
#include <gtest/gtest.h>

#include <cstring>

#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

void expect_bundled_equals(const std::string& file, const PointCloud& generated) {
  const std::string path = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/" + file;
  io::PcdHeader h;
  const PointCloud bundled = io::read_pcd(path, {}, &h);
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

TEST(DemoMap, BundledMapMatchesItsGenerator) { expect_bundled_equals("block.pcd", testing::make_town_block_cloud()); }
TEST(DemoMap, BundledScanMatchesItsGenerator) { expect_bundled_equals("scan.pcd", testing::make_town_block_scan()); }

}  // namespace
}  // namespace ndtloc
