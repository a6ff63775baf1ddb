// Mutated and truncated PCD files never crash or read out of bounds (run under ASan/UBSan in CI):
// each either parses or fails with a PcdError; every truncation that removes data fails.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using io::PcdData;

struct Sample {
  std::string name;
  std::string bytes;
  PcdData data;
};

std::vector<Sample> generated_samples() {
  std::vector<Sample> s;
  const PointCloud mixed = testing::make_all_types_cloud(40, 1, 21, true);
  const PointCloud organized = testing::make_all_types_cloud(8, 5, 22, true);
  const PointCloud xyzi = testing::make_xyzi_cloud(300, 23);
  for (auto enc : {PcdData::Ascii, PcdData::Binary, PcdData::BinaryCompressed}) {
    const std::string e(io::to_string(enc));
    s.push_back({"mixed-" + e, io::encode_pcd(mixed, enc), enc});
    s.push_back({"organized-" + e, io::encode_pcd(organized, enc), enc});
    s.push_back({"xyzi-" + e, io::encode_pcd(xyzi, enc), enc});
  }
  return s;
}

std::vector<Sample> real_samples() {
  std::vector<Sample> s;
  const auto data = testing::shared_data();
  if (!data) return s;
  // Small files of each encoding, and the organized one.
  for (const char* f : {"pcl-test/octants.pcd", "pcl-test/nhood_test.pcd", "pcl-test/bun4.pcd",
                        "pcl-test/curve_close.pcd", "pcl-test/colored_cloud.pcd", "pcl-test/car6.pcd",
                        "pcl-test/milk_color.pcd", "pcl-test/brisk_descriptors_gt.pcd"}) {
    const auto path = (*data / "pcd" / f).string();
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    s.push_back({f, bytes, io::parse_pcd_header(std::as_bytes(std::span(bytes)), f).data});
  }
  return s;
}

// Parses; returns true when it parsed, false on a PcdError. Anything else fails the test.
bool parses(const std::string& bytes, const std::string& what) {
  try {
    const PointCloud c = io::parse_pcd(std::as_bytes(std::span(bytes)), "mutant.pcd");
    // Touch every byte so that a cloud that claims more than it holds would be caught by ASan.
    volatile unsigned sum = 0;
    for (std::size_t f = 0; f < c.fields().size(); ++f)
      for (std::byte b : c.column_bytes(f)) sum = sum + static_cast<unsigned>(b);
    (void)count_non_finite(c);
    (void)finite_bounds(c);
    return true;
  } catch (const io::PcdError& e) {
    EXPECT_NE(std::string(e.what()).find("mutant.pcd: "), std::string::npos) << what << ": " << e.what();
    return false;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not a PcdError: " << e.what();
    return false;
  }
}

std::string mutate(const std::string& in, std::mt19937& rng) {
  std::string s = in;
  const std::size_t header_end = std::min(s.size(), s.find("DATA") == std::string::npos ? s.size() : s.find("DATA") + 30);
  auto pos = [&](bool in_header) {
    const std::size_t n = in_header ? header_end : s.size();
    return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  static const char* tokens[] = {"0", "1", "-1", "4", "8", "99999999", "18446744073709551615", "nan", "inf", "F", "U",
                                 "I", "x", " ", "\n", "\r\n", "#", "DATA", "ascii", "binary", "binary_compressed",
                                 "COUNT", "1e400", "0x10", "+3", "\t"};
  const int kinds = 1 + static_cast<int>(rng() % 3);
  for (int k = 0; k < kinds && !s.empty(); ++k) {
    switch (rng() % 6) {
      case 0: s[pos(false)] = static_cast<char>(rng()); break;                     // random byte anywhere
      case 1: s[pos(true)] = static_cast<char>(rng()); break;                      // random byte in the header
      case 2: s.insert(pos(true), tokens[rng() % std::size(tokens)]); break;       // header token
      case 3: s.erase(pos(false), 1 + rng() % 16); break;                          // lose bytes
      case 4: s.replace(pos(true), 1 + rng() % 4, tokens[rng() % std::size(tokens)]); break;
      case 5: s.insert(pos(false), std::string(1 + rng() % 8, static_cast<char>(rng()))); break;
    }
  }
  return s;
}

void fuzz(const std::vector<Sample>& samples, int per_sample) {
  for (const auto& sample : samples) {
    std::mt19937 rng(12345);
    int parsed = 0;
    for (int i = 0; i < per_sample; ++i) parsed += parses(mutate(sample.bytes, rng), sample.name + " mutation " + std::to_string(i));
    ::testing::Test::RecordProperty(sample.name + "_parsed", parsed);
  }
}

TEST(PcdFuzz, MutatedGeneratedFilesParseOrFailCleanly) { fuzz(generated_samples(), 400); }

TEST(PcdFuzz, MutatedRealFilesParseOrFailCleanly) {
  if (!testing::shared_data()) GTEST_SKIP() << "../shared/data is absent: real-data test skipped";
  fuzz(real_samples(), 300);
}

// Every prefix of a binary file that cuts into its data fails. For ascii every prefix that ends before the last row starts fails;
// a cut inside the last row can leave a shorter valid number, which no reader can tell from the real one.
void truncations(const std::vector<Sample>& samples) {
  for (const auto& s : samples) {
    ASSERT_TRUE(parses(s.bytes, s.name)) << s.name;
    // Files may carry bytes after their data (old PCL writers padded to a page): cuts there are harmless.
    const auto h = io::parse_pcd_header(std::as_bytes(std::span(s.bytes)), s.name);
    std::size_t must_fail_below = h.data_offset + h.points * h.point_step();
    if (s.data == PcdData::BinaryCompressed) {
      std::uint32_t compressed = 0;
      std::memcpy(&compressed, s.bytes.data() + h.data_offset, 4);
      must_fail_below = h.data_offset + 8 + compressed;
    } else if (s.data == PcdData::Ascii) {
      const std::size_t end = s.bytes.find_last_not_of("\r\n \t");
      must_fail_below = s.bytes.rfind('\n', end) + 1;
    }
    const std::size_t step = std::max<std::size_t>(1, must_fail_below / 3000);  // at most a few thousand cuts a file
    for (std::size_t n = 0; n < must_fail_below; n += step)
      EXPECT_FALSE(parses(s.bytes.substr(0, n), s.name + " cut at " + std::to_string(n))) << s.name << " cut at " << n;
  }
}

TEST(PcdFuzz, EveryTruncationOfGeneratedFilesFails) { truncations(generated_samples()); }

TEST(PcdFuzz, EveryTruncationOfRealFilesFails) {
  if (!testing::shared_data()) GTEST_SKIP() << "../shared/data is absent: real-data test skipped";
  truncations(real_samples());
}

}  // namespace
}  // namespace ndtloc
