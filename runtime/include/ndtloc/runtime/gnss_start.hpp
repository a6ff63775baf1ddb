// A start pose from GNSS (`initial_pose: gnss`): the map's datum puts the fixes into the map frame,
// the newest good fix is the position and the track of the fixes over the last metres the heading,
// so no compass and no ground truth is needed. The chord of a track points where the vehicle headed
// at the track's middle; the yaw turned since then (from the odometry or the gyro, when there is
// one) brings it to the scan, and the position is carried along the track to the scan's
// stamp. The localizer's search absorbs what remains (a fix's metre, a few degrees).
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/runtime/map_datum.hpp"

namespace ndtloc::runtime {

struct GnssStartOptions {
  double max_sigma = 3.0;    // m: a fix reporting a worse horizontal accuracy is not used
  double min_track = 10.0;   // m between the fixes a heading is taken from ...
  double max_track_s = 15.0; // ... within this long (a slower start waits for more)
};

class GnssStart {
 public:
  GnssStart(const MapDatum& datum, GnssStartOptions options = {});

  // A fix, in stamp order. Those that are not a fix (status < 0, not finite, too inaccurate) are
  // counted and not used.
  void add(const io::msg::NavSatFix& fix);

  // The start at `stamp` once the fixes give one. `yaw_turned(from, to)`: the yaw (rad) the vehicle
  // turned between two stamps, or empty: the track is taken as straight.
  std::optional<Eigen::Isometry3d> pose(double stamp, const std::function<double(double, double)>& yaw_turned = {}) const;
  // The newest good fix in the map frame and its horizontal standard deviation (0: not reported),
  // for a search of the disk around it.
  struct Position {
    double stamp = 0;
    Eigen::Vector3d map = Eigen::Vector3d::Zero();
    double sigma = 0;
  };
  std::optional<Position> latest() const;
  // Why there is none yet ("no fix", "a 4.2 m track, waiting for 10 m").
  std::string waiting_for() const;

  std::uint64_t used() const { return used_; }
  std::uint64_t refused() const { return refused_; }

 private:
  struct Fix {
    double t;
    Eigen::Vector3d p;  // map frame
    double sigma;
  };
  Eigen::Isometry3d map_from_enu_;
  MapDatum datum_;
  GnssStartOptions options_;
  std::deque<Fix> fixes_;  // the last max_track_s of good fixes
  std::uint64_t used_ = 0, refused_ = 0;
};

}  // namespace ndtloc::runtime
