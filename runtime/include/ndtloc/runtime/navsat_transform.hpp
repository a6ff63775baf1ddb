// robot_localization's navsat_transform without the middleware: GNSS fixes into the filter's world
// frame. Once there is a fix, an earth-referenced heading (an IMU's yaw, or the filtered odometry's
// with use_odometry_yaw) and the robot's pose in the world frame, the world <- cartesian transform is
// fixed (cartesian: UTM, or a local ENU frame at the first fix or the datum); every later fix is
// then a position in the world frame (/odometry/gps, for a pose input of the filter) and the filtered
// odometry goes back out as a fix (/gps/filtered). Conversions by GeographicLib.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ndtloc/io/ros_messages.hpp"

namespace ndtloc::runtime {

struct NavSatOptions {
  double magnetic_declination_radians = 0;
  double yaw_offset = 0;        // added to the IMU's yaw (pi/2 for an IMU that reads 0 facing north)
  bool zero_altitude = false;   // fixes on the world frame's z = 0
  bool use_odometry_yaw = false;  // the filtered odometry's yaw is earth-referenced: no IMU needed
  bool use_local_cartesian = false;  // ENU at the datum / first fix instead of UTM
  // The heading from the track instead of a compass: the world <- cartesian yaw fitted to the fixes
  // against the filtered positions once the fixes span track_min_extent_m (an IMU's yaw is often
  // magnetic, or north-referenced, or disturbed; a map's NDT track is none of these).
  // Every later fix refines the fit until track_max_pairs (a drift-free track, as NDT's in a map,
  // only gets better; an odom frame's drift is averaged in).
  bool align_by_track = false;
  double track_min_extent_m = 15.0;
  std::size_t track_max_pairs = 2000;
  // [latitude, longitude, heading]: degrees, degrees, radians (ENU yaw of base_link); the world
  // frame's origin is there. wait_for_datum: no transform until a datum is given (set_datum).
  std::optional<std::array<double, 3>> datum;
  double datum_altitude = 0;  // the datum's ellipsoidal height (a map's datum file has one)
  bool wait_for_datum = false;
  std::string world_frame = "odom", base_link_frame = "base_link";
};

// Why fixes were not used.
struct NavSatCounters {
  std::uint64_t used = 0;         // turned into /odometry/gps
  std::uint64_t no_fix = 0;       // status NO_FIX (-1): not a fix
  std::uint64_t not_finite = 0;   // NaN/Inf latitude, longitude, altitude or covariance
  std::uint64_t before_transform = 0;  // came before the transform could be computed
};

class NavSatTransform {
 public:
  explicit NavSatTransform(NavSatOptions options);
  ~NavSatTransform();
  NavSatTransform(NavSatTransform&&) noexcept;
  NavSatTransform& operator=(NavSatTransform&&) noexcept;

  void set_datum(double latitude_deg, double longitude_deg, double heading_rad, double altitude = 0);
  // base_from_imu: the IMU's mounting (base_link <- imu frame); its yaw is removed from the reading.
  void add_imu(const io::msg::Imu& m, const Eigen::Isometry3d& base_from_imu);
  void add_odometry(const io::msg::Odometry& m);
  // The fix as a pose in the world frame (position and its covariance; orientation unset), once the
  // transform is known; base_from_gps: the antenna's mounting (its lever arm is removed).
  std::optional<io::msg::Odometry> add_fix(const io::msg::NavSatFix& m, const Eigen::Isometry3d& base_from_gps);
  // The latest filtered odometry as a fix (same header stamp), once the transform is known.
  std::optional<io::msg::NavSatFix> filtered_fix() const;

  // world <- cartesian (UTM or local ENU), once known.
  std::optional<Eigen::Isometry3d> world_from_cartesian() const;
  std::string cartesian_frame() const { return options_.use_local_cartesian ? "local_enu" : "utm"; }
  const NavSatCounters& counters() const { return counters_; }

 private:
  struct Geo;
  void try_compute();
  NavSatOptions options_;
  std::unique_ptr<Geo> geo_;  // the projection (a UTM zone or an ENU origin), fixed with the transform
  std::optional<Eigen::Isometry3d> world_from_cartesian_;
  std::optional<io::msg::NavSatFix> first_fix_;
  Eigen::Isometry3d first_fix_base_from_gps_ = Eigen::Isometry3d::Identity();
  std::optional<double> imu_yaw_;                // ENU yaw of base_link
  std::optional<io::msg::Odometry> odometry_;    // the latest
  NavSatCounters counters_;
  std::vector<Eigen::Vector2d> track_cartesian_, track_world_;  // align_by_track's pairs, bounded
  double track_dz_sum_ = 0;
  double track_rms_ = 0;

 public:
  // align_by_track: the residual of the fit that set the transform (0 before, or for other modes).
  double track_alignment_rms() const { return track_rms_; }
};

}  // namespace ndtloc::runtime
