// Every PCD in ../shared/data/pcd opens and reports the facts listed in ../shared/data/SOURCES.md.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

struct Expected {
  const char* path;
  std::size_t bytes;
  io::PcdData data;
  std::vector<std::string> names;
  std::string sizes, types, counts;  // one character per field, counts written out with spaces
  std::size_t width, height;
};

std::string type_letters(const std::vector<Field>& fields) {
  std::string s;
  for (const auto& f : fields) s += is_floating(f.type) ? 'F' : is_signed(f.type) ? 'I' : 'U';
  return s;
}
std::string size_digits(const std::vector<Field>& fields) {
  std::string s;
  for (const auto& f : fields) s += std::to_string(size_of(f.type));
  return s;
}
std::string count_list(const std::vector<Field>& fields) {
  std::string s;
  for (const auto& f : fields) s += (s.empty() ? "" : " ") + std::to_string(f.count);
  return s;
}

using D = io::PcdData;
const std::vector<Expected> kFiles = {
    {"maps/hdl_map2.pcd", 1617470, D::Binary, {"x", "y", "z", "intensity"}, "4444", "FFFF", "1 1 1 1", 101080, 1},
    {"ndt-pair/251370668.pcd", 1105596, D::Binary, {"x", "y", "z", "intensity"}, "4444", "FFFF", "1 1 1 1", 69088, 1},
    {"ndt-pair/251371071.pcd", 1116860, D::Binary, {"x", "y", "z", "intensity"}, "4444", "FFFF", "1 1 1 1", 69792, 1},
    {"pcl-test/brisk_descriptors_gt.pcd", 101774, D::BinaryCompressed,
     {"brisk_scale", "brisk_orientation", "brisk_descriptor512"}, "441", "FFU", "1 1 64", 1534, 1},
    {"pcl-test/bun0.pcd", 32101, D::Ascii, {"x", "y", "z", "normal_x", "normal_y", "normal_z", "curvature"},
     "4444444", "FFFFFFF", "1 1 1 1 1 1 1", 397, 1},
    {"pcl-test/bun01.pcd", 5493, D::Ascii, {"x", "y", "z"}, "444", "FFF", "1 1 1", 200, 1},
    {"pcl-test/bun4.pcd", 9782, D::Ascii, {"x", "y", "z"}, "444", "FFF", "1 1 1", 361, 1},
    {"pcl-test/bunny.pcd", 10878, D::Ascii, {"x", "y", "z"}, "444", "FFF", "1 1 1", 397, 1},
    {"pcl-test/car6.pcd", 65638, D::BinaryCompressed, {"x", "y", "z"}, "444", "FFF", "1 1 1", 10031, 1},
    {"pcl-test/colored_cloud.pcd", 32241, D::Binary,
     {"x", "y", "z", "rgb", "normal_x", "normal_y", "normal_z", "curvature"}, "44444444", "FFFUFFFF",
     "1 1 1 1 1 1 1 1", 1, 1000},
    {"pcl-test/cturtle.pcd", 788633, D::BinaryCompressed, {"x", "y", "z", "intensity"}, "4444", "FFFF", "1 1 1 1",
     167198, 1},
    {"pcl-test/curve_close.pcd", 5416, D::Binary, {"x", "y", "z"}, "444", "FFF", "1 1 1", 110, 1},
    {"pcl-test/lamppost.pcd", 47146, D::Ascii, {"x", "y", "z"}, "444", "FFF", "1 1 1", 1771, 1},
    {"pcl-test/milk_color.pcd", 146087, D::BinaryCompressed, {"x", "y", "z", "rgba"}, "4444", "FFFU", "1 1 1 1", 13704,
     1},
    {"pcl-test/nhood_test.pcd", 1522, D::Ascii, {"x", "y", "z", "intensity"}, "4444", "FFFF", "1 1 1 1", 36, 1},
    {"pcl-test/octants.pcd", 279, D::Ascii, {"x", "y", "z"}, "444", "FFF", "1 1 1", 8, 1},
    {"pcl-test/office1_keypoints.pcd", 21274, D::Binary, {"x", "y", "z", "intensity"}, "4444", "FFFF", "1 1 1 1",
     1318, 1},
    {"pcl-test/sac_plane_test.pcd", 250720, D::Ascii, {"x", "y", "z", "normal_x", "normal_y", "normal_z", "curvature"},
     "4444444", "FFFFFFF", "1 1 1 1 1 1 1", 3283, 1},
    {"pcl-test/table_scene_mug_stereo_textured.pcd", 1726160, D::BinaryCompressed, {"x", "y", "z", "rgba"}, "4444",
     "FFFU", "1 1 1 1", 640, 480},
    {"room/room_scan1.pcd", 603904, D::BinaryCompressed, {"x", "y", "z"}, "444", "FFF", "1 1 1", 112586, 1},
    {"room/room_scan2.pcd", 606419, D::BinaryCompressed, {"x", "y", "z"}, "444", "FFF", "1 1 1", 112624, 1},
};

TEST(PcdRealData, EveryFileReportsItsHeaderFacts) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  for (const auto& e : kFiles) {
    SCOPED_TRACE(e.path);
    const auto path = (data / "pcd" / e.path).string();
    ASSERT_EQ(std::filesystem::file_size(path), e.bytes);
    io::PcdHeader h;
    const PointCloud cloud = io::read_pcd(path, {}, &h);
    EXPECT_EQ(h.data, e.data);
    std::vector<std::string> names;
    for (const auto& f : h.fields) names.push_back(f.name);
    EXPECT_EQ(names, e.names);
    EXPECT_EQ(size_digits(h.fields), e.sizes);
    EXPECT_EQ(type_letters(h.fields), e.types);
    EXPECT_EQ(count_list(h.fields), e.counts);
    EXPECT_EQ(h.width, e.width);
    EXPECT_EQ(h.height, e.height);
    EXPECT_EQ(h.points, e.width * e.height);
    EXPECT_EQ(cloud.size(), h.points);
    EXPECT_EQ(cloud.width(), e.width);
    EXPECT_EQ(cloud.height(), e.height);
    EXPECT_EQ(cloud.fields(), h.fields);
  }
}

TEST(PcdRealData, OldVersionHeadersWithoutViewpoint) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  for (const char* f : {"bun4.pcd", "bunny.pcd", "bun01.pcd", "nhood_test.pcd"}) {
    const auto h = io::read_pcd_header((data / "pcd/pcl-test" / f).string());
    EXPECT_EQ(h.version, ".5") << f;
    EXPECT_FALSE(h.has_viewpoint) << f;
    EXPECT_EQ(h.viewpoint, Viewpoint{}) << f;
  }
}

TEST(PcdRealData, OrganizedStereoCloudHasItsNonFinitePointsAndViewpoint) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto path = (data / "pcd/pcl-test/table_scene_mug_stereo_textured.pcd").string();
  const PointCloud cloud = io::read_pcd(path);
  EXPECT_TRUE(cloud.is_organized());
  EXPECT_EQ(count_non_finite(cloud), 97920u);
  EXPECT_EQ(cloud.viewpoint, (Viewpoint{{0, 0, 0}, {0, 1, 0, 0}}));
  // Values decoded independently (Python LZF + struct) from the file.
  const auto x = cloud.column<float>("x"), y = cloud.column<float>("y"), z = cloud.column<float>("z");
  const auto rgba = cloud.column<std::uint32_t>("rgba");
  EXPECT_TRUE(std::isnan(x[0]));
  EXPECT_EQ(rgba[0], 4290772992u);
  const std::size_t mid = 240 * 640 + 320;
  EXPECT_FLOAT_EQ(x[mid], 0.00018884000019170344f);
  EXPECT_FLOAT_EQ(y[mid], 0.016286000609397888f);
  EXPECT_FLOAT_EQ(z[mid], 0.9440799951553345f);
  EXPECT_EQ(rgba[mid], 4278190120u);

  const PointCloud finite = io::read_pcd(path, {io::NonFinite::Drop});
  EXPECT_EQ(finite.size(), 307200u - 97920u);
  EXPECT_FALSE(finite.is_organized());
  EXPECT_EQ(count_non_finite(finite), 0u);
}

TEST(PcdRealData, KnownPointsPerEncoding) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  struct Point {
    const char* file;
    std::size_t index;
    std::vector<double> values;  // the first scalar of each field
  };
  // binary and binary_compressed values decoded independently with Python; ascii values copied from the text.
  const std::vector<Point> points = {
      {"ndt-pair/251370668.pcd", 0, {0.0031398916617035866, 2.570034980773926, -1.5241568088531494, 68.0}},
      {"ndt-pair/251370668.pcd", 69087, {-0.004370204173028469, 1.9261064529418945, 0.3628981113433838, 36.0}},
      {"maps/hdl_map2.pcd", 101079, {13.921614646911621, 14.226113319396973, 1.0463775396347046, 0.0}},
      {"pcl-test/colored_cloud.pcd",
       999,
       {0.2712914049625397, -0.3860686123371124, 0.9129999876022339, 4289246640.0, 0.028721418231725693,
        0.9973661303520203, 0.06660199165344238, 0.04019419103860855}},
      {"room/room_scan1.pcd", 56000, {-1.3119930028915405, -0.6297211050987244, -1.2828580141067505}},
      {"room/room_scan1.pcd", 112585, {0.0016759870341047645, 0.0008218492730520666, -0.10998419672250748}},
      {"pcl-test/cturtle.pcd", 167197, {1.4197180271148682, -0.09269300103187561, 1.4056340456008911, 0.9960780143737793}},
      {"pcl-test/bun0.pcd",
       0,
       {0.0054215998, 0.11349, 0.040748999, -0.16884723, -0.45159745, -0.87609947, 0.0030943851}},
      {"pcl-test/bun0.pcd",
       396,
       {-0.077930003, 0.17516001, -0.044399999, -0.18629308, -0.85293317, -0.48764735, 0.01566753}},
      {"pcl-test/bun4.pcd", 0, {0.053026, 0.11349, 0.077131}},
      {"pcl-test/nhood_test.pcd", 35, {-1.026962, -0.708977, 1.562899, 0.003582}},  // last row, no final newline
  };
  for (const auto& p : points) {
    SCOPED_TRACE(std::string(p.file) + " #" + std::to_string(p.index));
    const PointCloud cloud = io::read_pcd((data / "pcd" / p.file).string());
    ASSERT_EQ(cloud.fields().size(), p.values.size());
    for (std::size_t f = 0; f < p.values.size(); ++f) {
      const double got = column_as_double(cloud, cloud.fields()[f].name)[p.index];
      const double want = is_floating(cloud.fields()[f].type) ? static_cast<float>(p.values[f]) : p.values[f];
      EXPECT_EQ(got, want) << cloud.fields()[f].name;
    }
  }
}

TEST(PcdRealData, DescriptorFieldWithCount64) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const PointCloud cloud = io::read_pcd((data / "pcd/pcl-test/brisk_descriptors_gt.pcd").string());
  EXPECT_EQ(cloud.column<std::uint8_t>("brisk_descriptor512").size(), 1534u * 64u);
  EXPECT_EQ(count_non_finite(cloud), 0u);
  EXPECT_FALSE(finite_bounds(cloud).valid);  // no x/y/z
}

TEST(PcdRealData, EveryFileRoundTripsThroughEveryEncoding) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  for (const auto& e : kFiles) {
    SCOPED_TRACE(e.path);
    const PointCloud cloud = io::read_pcd((data / "pcd" / e.path).string());
    for (auto enc : {D::Ascii, D::Binary, D::BinaryCompressed}) {
      const std::string bytes = io::encode_pcd(cloud, enc);
      const PointCloud back = io::parse_pcd(std::as_bytes(std::span(bytes)), "memory");
      ASSERT_EQ(back.fields(), cloud.fields());
      ASSERT_EQ(back.width(), cloud.width());
      ASSERT_EQ(back.height(), cloud.height());
      EXPECT_EQ(back.viewpoint, cloud.viewpoint);
      for (std::size_t f = 0; f < cloud.fields().size(); ++f) {
        const auto a = cloud.column_bytes(f), b = back.column_bytes(f);
        if (enc != D::Ascii || !is_floating(cloud.fields()[f].type)) {
          EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << cloud.fields()[f].name;
        } else {
          const auto va = column_as_double(cloud, cloud.fields()[f].name);
          const auto vb = column_as_double(back, cloud.fields()[f].name);
          for (std::size_t i = 0; i < va.size(); ++i)
            if (!(std::isnan(va[i]) && std::isnan(vb[i]))) {
              ASSERT_EQ(va[i], vb[i]) << cloud.fields()[f].name << i;
            }
        }
      }
    }
  }
}

}  // namespace
}  // namespace ndtloc
