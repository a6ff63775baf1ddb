// PCD round trips, header variants and error messages on generated files, so that a checkout without
// ../shared still tests every encoding and field type.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using io::PcdData;

std::span<const std::byte> as_bytes(const std::string& s) { return std::as_bytes(std::span(s)); }
PointCloud parse(const std::string& s, const io::PcdReadOptions& o = {}) { return io::parse_pcd(as_bytes(s), "t.pcd", o); }

// Bitwise equality of two clouds, except that NaN equals NaN in floating fields when `nan_any`.
void expect_same(const PointCloud& a, const PointCloud& b, bool nan_any) {
  ASSERT_EQ(a.fields(), b.fields());
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  EXPECT_EQ(a.viewpoint, b.viewpoint);
  for (std::size_t f = 0; f < a.fields().size(); ++f) {
    const auto& field = a.fields()[f];
    const auto ca = a.column_bytes(f), cb = b.column_bytes(f);
    if (!nan_any || !is_floating(field.type)) {
      EXPECT_EQ(std::memcmp(ca.data(), cb.data(), ca.size()), 0) << field.name;
      continue;
    }
    const std::size_t n = a.size() * field.count;
    for (std::size_t i = 0; i < n; ++i) {
      double va, vb;
      if (field.type == ScalarType::Float32) {
        float x, y;
        std::memcpy(&x, ca.data() + 4 * i, 4);
        std::memcpy(&y, cb.data() + 4 * i, 4);
        va = x, vb = y;
      } else {
        std::memcpy(&va, ca.data() + 8 * i, 8);
        std::memcpy(&vb, cb.data() + 8 * i, 8);
      }
      if (std::isnan(va)) {
        EXPECT_TRUE(std::isnan(vb)) << field.name << "[" << i << "]";
      } else {
        ASSERT_EQ(va, vb) << field.name << "[" << i << "]";
      }
    }
  }
}

class RoundTrip : public ::testing::TestWithParam<PcdData> {};

TEST_P(RoundTrip, AllFieldTypesUnorganized) {
  const PointCloud cloud = testing::make_all_types_cloud(1000, 1, 7, true);
  expect_same(cloud, parse(io::encode_pcd(cloud, GetParam())), GetParam() == PcdData::Ascii);
}

TEST_P(RoundTrip, AllFieldTypesOrganized) {
  const PointCloud cloud = testing::make_all_types_cloud(32, 24, 8, true);
  const PointCloud back = parse(io::encode_pcd(cloud, GetParam()));
  EXPECT_TRUE(back.is_organized());
  expect_same(cloud, back, GetParam() == PcdData::Ascii);
}

TEST_P(RoundTrip, EmptyCloud) {
  const PointCloud cloud = testing::make_all_types_cloud(0, 1, 9, false);
  const PointCloud back = parse(io::encode_pcd(cloud, GetParam()));
  EXPECT_EQ(back.size(), 0u);
  EXPECT_EQ(back.fields(), cloud.fields());
}

TEST_P(RoundTrip, LargerThanOneParseChunkAndThreadCountIndependent) {
  const PointCloud cloud = testing::make_xyzi_cloud(200000, 3);
  const std::string bytes = io::encode_pcd(cloud, GetParam());
  const PointCloud one = io::parse_pcd(as_bytes(bytes), "t", {io::NonFinite::Keep, 1});
  const PointCloud two = io::parse_pcd(as_bytes(bytes), "t", {io::NonFinite::Keep, 2});
  expect_same(cloud, one, false);
  expect_same(one, two, false);
  EXPECT_EQ(io::encode_pcd(cloud, GetParam(), 1), io::encode_pcd(cloud, GetParam(), 2));
}

TEST_P(RoundTrip, DropNonFinite) {
  const PointCloud cloud = testing::make_all_types_cloud(16, 4, 10, true);
  ASSERT_EQ(count_non_finite(cloud), 4u);
  const PointCloud back = parse(io::encode_pcd(cloud, GetParam()), {io::NonFinite::Drop, 0});
  EXPECT_EQ(back.size(), 60u);
  EXPECT_EQ(back.height(), 1u);
  EXPECT_EQ(count_non_finite(back), 0u);
  // The surviving points keep every field: point 2 of the original is point 1 after dropping point 1.
  EXPECT_EQ(back.column<std::int64_t>("i64")[1], cloud.column<std::int64_t>("i64")[2]);
}

TEST_P(RoundTrip, WritesFilesToo) {
  testing::TempDir dir;
  const PointCloud cloud = testing::make_all_types_cloud(100, 1, 11, false);
  io::write_pcd(dir.file("a.pcd"), cloud, GetParam());
  io::PcdHeader h;
  expect_same(cloud, io::read_pcd(dir.file("a.pcd"), {}, &h), false);
  EXPECT_EQ(h.data, GetParam());
  EXPECT_EQ(h.version, "0.7");
  EXPECT_TRUE(h.has_viewpoint);
}

INSTANTIATE_TEST_SUITE_P(Pcd, RoundTrip, ::testing::Values(PcdData::Ascii, PcdData::Binary, PcdData::BinaryCompressed),
                         [](const auto& info) { return std::string(io::to_string(info.param)); });

TEST(PcdHeader, OptionalLinesInAnyOrderCommentsCrlfAndTabs) {
  const std::string text =
      "# a comment\r\n"
      "VERSION .6\r\n"
      "\r\n"
      "FIELDS x y\tz  ring\r\n"
      "# another\r\n"
      "TYPE F F F U\r\n"
      "SIZE 4 4 4 2\r\n"
      "HEIGHT 1\r\n"
      "WIDTH 2\r\n"
      "POINTS 2\r\n"
      "DATA ascii\r\n"
      "1 2 3 4\r\n"
      "\r\n"
      "  -1.5\t2.5e3 nan 65535  \r\n";
  io::PcdHeader h;
  const PointCloud c = io::parse_pcd(as_bytes(text), "t.pcd", {}, &h);
  EXPECT_EQ(h.version, ".6");
  EXPECT_FALSE(h.has_viewpoint);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.column<float>("y")[1], 2500.f);
  EXPECT_TRUE(std::isnan(c.column<float>("z")[1]));
  EXPECT_EQ(c.column<std::uint16_t>("ring")[1], 65535);
  EXPECT_EQ(count_non_finite(c), 1u);
}

TEST(PcdHeader, MissingCountMeansOneAndMissingWidthComesFromPoints) {
  const PointCloud c = parse("FIELDS x\nSIZE 8\nTYPE F\nPOINTS 3\nDATA ascii\n1\n2\n3\n");
  EXPECT_EQ(c.width(), 3u);
  EXPECT_EQ(c.column<double>("x")[2], 3.0);
}

TEST(PcdHeader, ViewpointIsKept) {
  const PointCloud c =
      parse("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 1 2 3 0 1 0 0\n"
            "POINTS 1\nDATA ascii\n0 0 0\n");
  EXPECT_EQ(c.viewpoint, (Viewpoint{{1, 2, 3}, {0, 1, 0, 0}}));
}

struct BadCase {
  const char* what;
  std::string file;
  std::string message;  // expected part of the error
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.what; }

class Malformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(Malformed, FailsWithAMessageNamingFileAndPlace) {
  try {
    parse(GetParam().file);
    FAIL() << "parsed: " << GetParam().what;
  } catch (const io::PcdError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("t.pcd: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(GetParam().message), std::string::npos) << msg;
  }
}

const std::string kHead = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";

std::string binary_with_lying_compressed_size() {
  std::string s = kHead + "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {1000, 24};
  s.append(reinterpret_cast<const char*>(sizes), 8);
  s.append(10, '\0');
  return s;
}

std::string compressed_with_wrong_uncompressed_size() {
  std::string s = kHead + "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {2, 25};
  s.append(reinterpret_cast<const char*>(sizes), 8);
  s.append(2, '\0');
  return s;
}

std::string compressed_with_corrupt_stream() {
  std::string s = kHead + "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {4, 24};
  s.append(reinterpret_cast<const char*>(sizes), 8);
  s += "\xe0\xff\xff\xff";  // a back reference before the start of the output
  return s;
}

INSTANTIATE_TEST_SUITE_P(
    Pcd, Malformed,
    ::testing::Values(
        BadCase{"empty file", "", "no DATA line"},
        BadCase{"not a pcd", "hello world\n", "line 1: unknown header line 'hello'"},
        BadCase{"unknown version", "VERSION 2\n", "line 1: unsupported VERSION '2'"},
        BadCase{"points mismatch", "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA ascii\n",
                "line 7: POINTS 5 is not WIDTH * HEIGHT = 3 * 2"},
        BadCase{"size/type mismatch", "FIELDS x\nSIZE 2\nTYPE F\nWIDTH 1\nDATA ascii\n1\n",
                "line 5: field 'x': TYPE F with SIZE 2 is not a valid combination"},
        BadCase{"size count", "FIELDS x y\nSIZE 4\nTYPE F F\nWIDTH 1\nDATA ascii\n1 2\n", "SIZE has 1 values, FIELDS has 2"},
        BadCase{"bad type letter", "FIELDS x\nSIZE 4\nTYPE Q\nWIDTH 1\nDATA ascii\n1\n", "not a valid combination"},
        BadCase{"bad number", "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 1e3\nDATA ascii\n1\n", "line 4: WIDTH: '1e3' is not a valid number"},
        BadCase{"duplicate field", "FIELDS x x\nSIZE 4 4\nTYPE F F\nWIDTH 1\nDATA ascii\n1 2\n", "field 'x' appears twice"},
        BadCase{"unknown data", "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 1\nDATA zip\n", "line 5: unknown DATA 'zip'"},
        BadCase{"no fields", "WIDTH 1\nDATA ascii\n1\n", "FIELDS missing"},
        BadCase{"truncated binary", kHead + "DATA binary\n" + std::string(20, '\0'),
                "need 24 bytes of binary data, the file has 20 (truncated?)"},
        BadCase{"compressed size lies", binary_with_lying_compressed_size(), "compressed size 1000 exceeds the 10 bytes"},
        BadCase{"uncompressed size wrong", compressed_with_wrong_uncompressed_size(),
                "uncompressed size 25 is not POINTS * point size = 24"},
        BadCase{"corrupt lzf", compressed_with_corrupt_stream(), "LZF data"},
        BadCase{"compressed sizes missing", kHead + "DATA binary_compressed\n\x01\x00", "before the compressed and uncompressed sizes"},
        BadCase{"garbage in ascii row", kHead + "DATA ascii\n1 2 3\n4 five 6\n", "line 11: value 2: 'five' is not a valid float32"},
        BadCase{"too few values", kHead + "DATA ascii\n1 2 3\n4 5\n", "line 11: expected 3 values, found 2"},
        BadCase{"too many values", kHead + "DATA ascii\n1 2 3 4\n4 5 6\n", "line 10: more than the 3 values"},
        BadCase{"truncated ascii", kHead + "DATA ascii\n1 2 3\n", "found 1 rows of data, POINTS says 2"},
        BadCase{"integer out of range", "FIELDS r\nSIZE 1\nTYPE U\nWIDTH 1\nDATA ascii\n256\n",
                "line 6: value 1: value '256' out of range for uint8"},
        BadCase{"negative unsigned", "FIELDS r\nSIZE 2\nTYPE U\nWIDTH 1\nDATA ascii\n-1\n", "'-1' is not a valid uint16"},
        BadCase{"huge width, tiny file", "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 99999999999\nDATA binary\n", "(truncated?)"},
        BadCase{"overflowing width", "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 18446744073709551615\nHEIGHT 2\nDATA binary\n",
                "WIDTH * HEIGHT overflows"}),
    [](const auto& info) {
      std::string n = info.param.what;
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

TEST(PcdFiles, MissingFileNamesIt) {
  try {
    io::read_pcd("/nonexistent/dir/map.pcd");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/map.pcd: cannot open"), std::string::npos);
  }
}

TEST(PcdFiles, WriterRejectsFieldNamesPcdCannotHold) {
  PointCloud c({{"has space", ScalarType::Float32, 1}}, 1);
  EXPECT_THROW(io::encode_pcd(c, PcdData::Binary), io::PcdError);
}

}  // namespace
}  // namespace ndtloc
