// GNSS in the simulator and into the map: simulated fixes (noise, outages, multipath), the map's
// datum file, and fixes brought into the map frame by navsat_transform with that datum.
#include <cmath>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/runtime/gnss_start.hpp"
#include "ndtloc/runtime/map_datum.hpp"
#include "ndtloc/runtime/navsat_transform.hpp"
#include "ndtloc/sim/gnss.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

// 120 s along a circle of 50 m radius at 5 m/s.
Trajectory circle() {
  Trajectory t;
  for (int i = 0; i <= 12000; ++i) {
    const double time = 1000.0 + i * 0.01, a = time * 0.1;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = Eigen::Vector3d(50 * std::cos(a), 50 * std::sin(a), 2.0);
    p.linear() = Eigen::AngleAxisd(a + std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.poses.push_back({time, p, {}});
  }
  return t;
}

TEST(SimGnss, NoiseOutagesAndMultipathAreWhatWasAskedFor) {
  const Trajectory truth = circle();
  sim::GnssNoise n;
  n.bias_walk = 0;
  n.outage_every_s = 60, n.outage_s = 10;
  n.multipath_per_minute = 2;
  const auto fixes = sim::simulate_gnss(truth, n, 7);
  ASSERT_NEAR(static_cast<double>(fixes.size()), 120 * 5 + 1, 1);
  double sum = 0;
  int clean = 0, outage = 0, multipath = 0;
  for (const auto& f : fixes) {
    if (f.status < 0) ++outage;
    if (f.multipath) {
      ++multipath;
      continue;
    }
    const Eigen::Vector3d err = f.position - pose_at(truth, f.t, 1.0)->translation();
    sum += err.head<2>().squaredNorm();
    ++clean;
  }
  EXPECT_NEAR(std::sqrt(sum / clean / 2), 0.5, 0.05);  // per axis
  EXPECT_NEAR(outage, 2 * 10 * 5, 2);                   // two outages of 10 s
  EXPECT_GT(multipath, 0);
  // Deterministic by seed.
  EXPECT_EQ(sim::simulate_gnss(truth, n, 7).back().position, fixes.back().position);
}

TEST(MapDatum, WrittenBesideTheMapReadBackAndRefusedWhenWrong) {
  testing::TempDir dir;
  const std::string map = dir.file("town.pcd");
  EXPECT_FALSE(runtime::read_map_datum(map));
  runtime::write_map_datum(map, {{48.137154, 11.576124, 519.0}, 0.25});
  EXPECT_EQ(runtime::map_datum_path(map), dir.file("town.datum.yaml"));
  const auto d = runtime::read_map_datum(map);
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->origin.latitude, 48.137154, 1e-9);
  EXPECT_NEAR(d->yaw, 0.25, 1e-9);
  std::ofstream(dir.file("town.datum.yaml")) << "latitude: north\nlongitude: 11\n";
  try {
    runtime::read_map_datum(map);
    ADD_FAILURE() << "a datum that is not a number was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("town.datum.yaml: latitude"), std::string::npos) << e.what();
  }
  // ENU <-> WGS84 round trip, 1 km out.
  const runtime::GeoPoint o{48.137154, 11.576124, 519.0};
  const Eigen::Vector3d p(1000, -500, 12);
  EXPECT_LT((runtime::enu_of_wgs84(o, runtime::wgs84_of_enu(o, p)) - p).norm(), 1e-6);
}

// The simulator's fixes, as latitude and longitude from its world's datum, land in the map frame
// where the truth is, through the map's datum: no compass, no first fix needed.
TEST(MapDatum, SimulatedFixesComeIntoTheMapFrameThroughIt) {
  const Trajectory truth = circle();
  sim::GnssNoise n;
  const runtime::MapDatum datum{{48.137154, 11.576124, 519.0}, 0.0};
  runtime::NavSatOptions o;
  o.use_local_cartesian = true;
  o.world_frame = "map";
  o.datum = std::array<double, 3>{datum.origin.latitude, datum.origin.longitude, datum.yaw};
  o.datum_altitude = datum.origin.altitude;
  runtime::NavSatTransform navsat(o);
  double sum = 0;
  int count = 0;
  for (const auto& f : sim::simulate_gnss(truth, n, 3)) {
    const runtime::GeoPoint g = runtime::wgs84_of_enu(datum.origin, f.position);
    io::msg::NavSatFix fix;
    fix.header.stamp_ns = static_cast<std::int64_t>(f.t * 1e9);
    fix.latitude = g.latitude, fix.longitude = g.longitude, fix.altitude = g.altitude;
    fix.position_covariance = {0.25, 0, 0, 0, 0.25, 0, 0, 0, 1.0};
    const auto at = navsat.add_fix(fix, Eigen::Isometry3d::Identity());
    ASSERT_TRUE(at);
    EXPECT_LT((at->pose.position - f.position).norm(), 1e-6);  // the fix itself, exactly
    sum += (at->pose.position - pose_at(truth, f.t, 1.0)->translation()).head<2>().squaredNorm();
    ++count;
  }
  EXPECT_LT(std::sqrt(sum / count), 1.5);  // 0.5 m per axis and the bias walk
}

// The GNSS start on the circle, fixes without noise through a datum whose map x points north-east:
// no pose before the track is min_track long; then the position carried to the scan's stamp and the
// heading from the chord, brought to the newest fix by the yaw turned since the track's middle;
// fixes that are not fixes are counted and not used.
TEST(GnssStart, PositionAndHeadingFromTheTrackOfTheFixes) {
  const runtime::MapDatum datum{{48.137154, 11.576124, 519.0}, std::numbers::pi / 4};
  const Trajectory truth = circle();
  runtime::GnssStart start(datum, {.max_sigma = 3.0, .min_track = 10.0, .max_track_s = 15.0});
  const auto fix_at = [&](double t) {
    const Eigen::Vector3d enu = datum.map_from_enu().inverse() * pose_at(truth, t, 1.0)->translation();
    const runtime::GeoPoint g = runtime::wgs84_of_enu(datum.origin, enu);
    io::msg::NavSatFix f;
    f.header.stamp_ns = to_ns(t);
    f.latitude = g.latitude, f.longitude = g.longitude, f.altitude = g.altitude;
    f.position_covariance = {0.25, 0, 0, 0, 0.25, 0, 0, 0, 1.0};
    f.position_covariance_type = 2;
    return f;
  };
  io::msg::NavSatFix no_fix = fix_at(1000.0);
  no_fix.status = -1;
  start.add(no_fix);
  EXPECT_FALSE(start.pose(1000.0));
  EXPECT_NE(start.waiting_for().find("no usable GNSS fix yet (1 refused)"), std::string::npos);
  for (double t = 1000.0; t < 1001.5; t += 0.2) start.add(fix_at(t));
  EXPECT_FALSE(start.pose(1001.5));  // 7 m of track
  EXPECT_NE(start.waiting_for().find("waiting for 10 m"), std::string::npos) << start.waiting_for();
  for (double t = 1001.6; t < 1003.01; t += 0.2) start.add(fix_at(t));
  const double scan = 1003.05;
  const auto yaw_rate = [](double from, double to) { return 0.1 * (to - from); };  // the circle's
  const auto pose = start.pose(scan, yaw_rate);
  ASSERT_TRUE(pose);
  const Eigen::Isometry3d truth_pose = *pose_at(truth, scan, 1.0);
  const double yaw_error = std::abs(std::remainder(
      std::atan2(pose->linear()(1, 0), pose->linear()(0, 0)) - std::atan2(truth_pose.linear()(1, 0), truth_pose.linear()(0, 0)),
      2 * std::numbers::pi));
  EXPECT_LT(yaw_error, 0.2 * std::numbers::pi / 180);
  EXPECT_LT((pose->translation() - truth_pose.translation()).head<2>().norm(), 0.05);
  // Without the yaw turned: the chord's heading, the half of the turn behind.
  const auto straight = start.pose(scan);
  EXPECT_NEAR(Eigen::AngleAxisd(straight->linear().transpose() * pose->linear()).angle(), 0.1 * 2.0 / 2, 0.02);
  EXPECT_EQ(start.refused(), 1u);
}

}  // namespace
}  // namespace ndtloc
