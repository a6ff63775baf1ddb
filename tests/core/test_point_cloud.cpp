#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ndtloc/core/point_cloud.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

TEST(PointCloud, TypedColumnsAreAlignedAndChecked) {
  PointCloud c({{"x", ScalarType::Float32, 1}, {"ring", ScalarType::UInt16, 1}, {"h", ScalarType::Float64, 4}}, 10);
  EXPECT_EQ(c.column<float>("x").size(), 10u);
  EXPECT_EQ(c.column<double>("h").size(), 40u);
  EXPECT_TRUE(c.column<float>("absent").empty());
  EXPECT_THROW(c.column<float>("ring"), std::invalid_argument);
  for (std::size_t f = 0; f < c.fields().size(); ++f)
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(c.column_bytes(f).data()) % size_of(c.fields()[f].type), 0u);
  // Fields given together lie back to back when alignment allows, as PCD binary_compressed stores them;
  // here the doubles need 4 bytes of padding after the 10 uint16.
  EXPECT_TRUE(c.field_major_bytes().empty());
  PointCloud xyz({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1}}, 10);
  EXPECT_EQ(xyz.field_major_bytes().size(), 120u);
  EXPECT_EQ(xyz.field_major_bytes().data(), xyz.column_bytes(0).data());
  EXPECT_THROW(c.add_field({"x", ScalarType::Float32, 1}), std::invalid_argument);
  c.add_field({"_", ScalarType::UInt8, 3});
  c.add_field({"_", ScalarType::UInt8, 1});  // padding fields may repeat, as in PCL
  EXPECT_EQ(c.fields().size(), 5u);
}

TEST(PointCloud, CopyIsDeepAndSelectKeepsEveryField) {
  PointCloud a = testing::make_all_types_cloud(4, 3, 5, false);
  PointCloud b = a;
  b.column<float>("x")[0] = 42.f;
  EXPECT_NE(a.column<float>("x")[0], 42.f);
  const std::size_t idx[] = {11, 0, 5};
  const PointCloud s = a.select(idx);
  EXPECT_EQ(s.size(), 3u);
  EXPECT_FALSE(s.is_organized());
  EXPECT_EQ(s.column<std::uint64_t>("u64")[0], a.column<std::uint64_t>("u64")[11]);
  EXPECT_EQ(s.column<float>("normal")[3 * 2 + 1], a.column<float>("normal")[3 * 5 + 1]);
  EXPECT_EQ(s.viewpoint, a.viewpoint);
}

TEST(PointCloud, NonFiniteCountBoundsAndDrop) {
  PointCloud c({{"x", ScalarType::Float64, 1}, {"y", ScalarType::Float64, 1}, {"z", ScalarType::Float64, 1}}, 4);
  auto x = c.column<double>("x"), y = c.column<double>("y"), z = c.column<double>("z");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  x[0] = 1, y[0] = -2, z[0] = 3;
  x[1] = nan, y[1] = 100, z[1] = 100;
  x[2] = -4, y[2] = 5, z[2] = -6;
  x[3] = 0, y[3] = std::numeric_limits<double>::infinity(), z[3] = 0;
  EXPECT_EQ(count_non_finite(c), 2u);
  const Bounds b = finite_bounds(c);
  ASSERT_TRUE(b.valid);
  EXPECT_EQ(b.min, (std::array<double, 3>{-4, -2, -6}));
  EXPECT_EQ(b.max, (std::array<double, 3>{1, 5, 3}));
  const PointCloud d = drop_non_finite(c);
  EXPECT_EQ(d.size(), 2u);
  EXPECT_EQ(d.column<double>("x")[1], -4.0);
}

TEST(PointCloud, CloudsWithoutFloatXyzHaveNoNonFinitePoints) {
  PointCloud c({{"x", ScalarType::Int32, 1}, {"y", ScalarType::Int32, 1}, {"z", ScalarType::Int32, 1}}, 3);
  EXPECT_EQ(count_non_finite(c), 0u);
  EXPECT_FALSE(finite_bounds(c).valid);
  EXPECT_EQ(drop_non_finite(c).size(), 3u);
  EXPECT_FALSE(finite_bounds(PointCloud{}).valid);
}

}  // namespace
}  // namespace ndtloc
