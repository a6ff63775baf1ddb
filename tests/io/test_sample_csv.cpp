// The recorded samples a simulated drive writes and `ndtloc run` reads: GNSS fixes (gnss.csv) and
// wheel odometry (odom.csv). Values out of their range are refused with the file and the line.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "ndtloc/io/odometry_csv.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using testing::refusal;

TEST(SampleCsv, GnssFixesAreReadAsNavSatFix) {
  testing::TempDir dir;
  std::ofstream(dir.file("gnss.csv")) << "t,latitude,longitude,altitude,status,variance_east,variance_north,variance_up,"
                                         "multipath\n1.5,48.1372,11.5772,520.0,0,0.04,0.05,0.09,0\n"
                                         "1.6,48.1373,11.5773,520.5,-1,0.04,0.05,0.09,1\n";
  const auto fixes = io::read_gnss_csv(dir.file("gnss.csv"), "gps");
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_EQ(fixes[0].header.stamp_ns, 1'500'000'000);
  EXPECT_EQ(fixes[0].header.frame_id, "gps");
  EXPECT_DOUBLE_EQ(fixes[0].latitude, 48.1372);
  EXPECT_EQ(fixes[0].status, 0);
  EXPECT_EQ(fixes[1].status, -1);
  EXPECT_DOUBLE_EQ(fixes[1].position_covariance[4], 0.05);
}

// Found by fuzz_config: a status of 520 was cast to int8 (undefined behaviour).
TEST(SampleCsv, AGnssStatusOutOfRangeIsRefusedWithTheLine) {
  testing::TempDir dir;
  for (const char* status : {"520.0", "3", "-2", "0.5", "nan"}) {
    std::ofstream(dir.file("gnss.csv")) << "t,latitude,longitude,altitude,status,variance_east,variance_north,"
                                           "variance_up,multipath\n1.0,48.1372,11.5772,520.0,0,0.04,0.04,0.09,0\n"
                                        << "1.1,48.1372,11.5772,520.0," << status << ",0.04,0.04,0.09,0\n";
    const std::string why = refusal([&] { io::read_gnss_csv(dir.file("gnss.csv")); });
    EXPECT_NE(why.find("gnss.csv: line 3"), std::string::npos) << status << ": " << why;
    if (std::string(status) != "nan") { EXPECT_NE(why.find("status"), std::string::npos) << why; }
  }
}

TEST(SampleCsv, AMalformedOdometryLineIsRefusedWithTheLine) {
  testing::TempDir dir;
  std::ofstream(dir.file("odom.csv")) << "t,speed,yaw_rate\n0.0,1.0,0.0\n0.1,fast,0.0\n";
  const std::string why = refusal([&] { io::read_odometry_samples(dir.file("odom.csv")); });
  EXPECT_NE(why.find("odom.csv: line 3 is not t,speed,yaw_rate"), std::string::npos) << why;
}

}  // namespace
}  // namespace ndtloc
