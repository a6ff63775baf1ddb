#include "ndtloc/runtime/navsat_transform.hpp"

#include <cmath>

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include "ndtloc/core/fusion/inputs.hpp"
#include "ndtloc/core/fusion/track_alignment.hpp"

namespace ndtloc::runtime {

// The projection: one UTM zone (that of the first fix, so a route across a zone border stays in one
// plane) or an ENU frame at the datum.
struct NavSatTransform::Geo {
  bool local = false;
  int zone = 0;
  bool north = true;
  GeographicLib::LocalCartesian enu;

  // The projection for a route starting at (lat, lon, alt): its UTM zone, or ENU there.
  static std::unique_ptr<Geo> at(bool local, double lat, double lon, double alt) {
    auto g = std::make_unique<Geo>();
    g->local = local;
    if (local) {
      g->enu.Reset(lat, lon, alt);
    } else {
      double x = 0, y = 0;
      GeographicLib::UTMUPS::Forward(lat, lon, g->zone, g->north, x, y);
    }
    return g;
  }

  Eigen::Vector3d forward(double lat, double lon, double alt) const {
    if (local) {
      Eigen::Vector3d p;
      enu.Forward(lat, lon, alt, p.x(), p.y(), p.z());
      return p;
    }
    int z = 0;
    bool n = true;
    double x = 0, y = 0, gamma = 0, k = 0;
    GeographicLib::UTMUPS::Forward(lat, lon, z, n, x, y, gamma, k, zone);
    return {x, y, alt};
  }
  Eigen::Vector3d reverse(const Eigen::Vector3d& p) const {
    double lat = 0, lon = 0, alt = p.z();
    if (local)
      enu.Reverse(p.x(), p.y(), p.z(), lat, lon, alt);
    else
      GeographicLib::UTMUPS::Reverse(zone, north, p.x(), p.y(), lat, lon);
    return {lat, lon, alt};
  }
};

namespace {

double yaw_of(const Eigen::Matrix3d& r) { return fusion::to_rpy(r).z(); }

Eigen::Isometry3d planar(const Eigen::Vector3d& t, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = t;
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

bool finite(const io::msg::NavSatFix& m) {
  if (!std::isfinite(m.latitude) || !std::isfinite(m.longitude) || !std::isfinite(m.altitude)) return false;
  for (double c : m.position_covariance)
    if (!std::isfinite(c)) return false;
  return true;
}

}  // namespace

NavSatTransform::NavSatTransform(NavSatOptions options) : options_(std::move(options)) {
  if (options_.datum) set_datum((*options_.datum)[0], (*options_.datum)[1], (*options_.datum)[2], options_.datum_altitude);
}
NavSatTransform::~NavSatTransform() = default;
NavSatTransform::NavSatTransform(NavSatTransform&&) noexcept = default;
NavSatTransform& NavSatTransform::operator=(NavSatTransform&&) noexcept = default;

void NavSatTransform::set_datum(double latitude_deg, double longitude_deg, double heading_rad, double altitude) {
  // The world frame's origin is at the datum, its x axis at ENU heading `heading`.
  geo_ = Geo::at(options_.use_local_cartesian, latitude_deg, longitude_deg, altitude);
  const Eigen::Vector3d origin = geo_->forward(latitude_deg, longitude_deg, altitude);
  world_from_cartesian_ = planar(Eigen::Vector3d::Zero(), 0.0) * planar(origin, heading_rad).inverse();
  options_.datum = std::array<double, 3>{latitude_deg, longitude_deg, heading_rad};
  options_.datum_altitude = altitude;
}

void NavSatTransform::add_imu(const io::msg::Imu& m, const Eigen::Isometry3d& base_from_imu) {
  if (!m.orientation.coeffs().allFinite() || m.orientation.coeffs().isZero(0)) return;
  // The sensor's earth-referenced attitude less its mounting: the vehicle's heading.
  const Eigen::Matrix3d attitude = m.orientation.normalized().toRotationMatrix() * base_from_imu.rotation().transpose();
  imu_yaw_ = yaw_of(attitude) + options_.magnetic_declination_radians + options_.yaw_offset;
  try_compute();
}

void NavSatTransform::add_odometry(const io::msg::Odometry& m) {
  odometry_ = m;
  if (options_.use_odometry_yaw) imu_yaw_ = yaw_of(m.pose.orientation.normalized().toRotationMatrix());
  try_compute();
}

void NavSatTransform::try_compute() {
  if (world_from_cartesian_ || options_.wait_for_datum || options_.align_by_track || !first_fix_ || !imu_yaw_ ||
      !odometry_)
    return;
  const io::msg::NavSatFix& f = *first_fix_;
  geo_ = Geo::at(options_.use_local_cartesian, f.latitude, f.longitude, f.altitude);
  // The robot's origin in the cartesian frame: the antenna's position less its lever arm, turned by
  // the heading. Then world <- cartesian = (robot in world, yaw only) (robot in cartesian)^-1, the
  // odometry's roll and pitch left out as the heading has none.
  const Eigen::Vector3d antenna = geo_->forward(f.latitude, f.longitude, f.altitude);
  const Eigen::Isometry3d heading = planar(Eigen::Vector3d::Zero(), *imu_yaw_);
  const Eigen::Vector3d robot = antenna - heading.rotation() * first_fix_base_from_gps_.translation();
  const Eigen::Isometry3d robot_in_world =
      planar(odometry_->pose.position, yaw_of(odometry_->pose.orientation.normalized().toRotationMatrix()));
  world_from_cartesian_ = robot_in_world * planar(robot, *imu_yaw_).inverse();
}

std::optional<io::msg::Odometry> NavSatTransform::add_fix(const io::msg::NavSatFix& m, const Eigen::Isometry3d& base_from_gps) {
  if (m.status < 0) {
    ++counters_.no_fix;
    return std::nullopt;
  }
  if (!finite(m)) {
    ++counters_.not_finite;
    return std::nullopt;
  }
  if (options_.align_by_track && !options_.wait_for_datum && !options_.datum) {
    if (!geo_) geo_ = Geo::at(options_.use_local_cartesian, m.latitude, m.longitude, m.altitude);
    // Every fix with a filtered position refines the fit, up to track_max_pairs (then it stays).
    if (odometry_ && track_cartesian_.size() < options_.track_max_pairs) {
      const Eigen::Vector3d c = geo_->forward(m.latitude, m.longitude, m.altitude);
      track_cartesian_.push_back(c.head<2>());
      track_world_.push_back(odometry_->pose.position.head<2>());
      track_dz_sum_ += odometry_->pose.position.z() - c.z();
      const fusion::PlanarAlignment a = fusion::align_tracks(track_cartesian_, track_world_);
      if (a.pairs >= 10 && a.extent >= options_.track_min_extent_m) {
        world_from_cartesian_ = a.transform(track_dz_sum_ / a.pairs);
        track_rms_ = a.rms;
      }
    }
    if (!world_from_cartesian_) {
      ++counters_.before_transform;
      return std::nullopt;
    }
  }
  if (!world_from_cartesian_) {
    first_fix_ = m;
    first_fix_base_from_gps_ = base_from_gps;
    try_compute();
    if (!world_from_cartesian_) {
      ++counters_.before_transform;
      return std::nullopt;
    }
  }
  const Eigen::Vector3d antenna = geo_->forward(m.latitude, m.longitude, m.altitude);
  Eigen::Vector3d p = *world_from_cartesian_ * antenna;
  // The lever arm, turned by the robot's heading in the world (the latest estimate's).
  if (odometry_) p -= odometry_->pose.orientation.normalized().toRotationMatrix() * base_from_gps.translation();
  if (options_.zero_altitude) p.z() = 0;
  io::msg::Odometry out;
  out.header = {m.header.stamp_ns, options_.world_frame};
  out.child_frame_id = options_.base_link_frame;
  out.pose.position = p;
  const Eigen::Matrix3d r = world_from_cartesian_->rotation();
  const Eigen::Matrix3d cov = r * Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.position_covariance.data()) *
                              r.transpose();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.pose.covariance[static_cast<std::size_t>(6 * i + j)] = cov(i, j);
  ++counters_.used;
  return out;
}

std::optional<io::msg::NavSatFix> NavSatTransform::filtered_fix() const {
  if (!world_from_cartesian_ || !odometry_ || !geo_) return std::nullopt;
  const Eigen::Vector3d c = world_from_cartesian_->inverse() * odometry_->pose.position;
  const Eigen::Vector3d lla = geo_->reverse(c);
  io::msg::NavSatFix f;
  f.header = {odometry_->header.stamp_ns, options_.base_link_frame};
  f.status = 0;
  f.latitude = lla.x(), f.longitude = lla.y(), f.altitude = lla.z();
  const Eigen::Matrix3d r = world_from_cartesian_->rotation().transpose();
  Eigen::Matrix3d pc;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pc(i, j) = odometry_->pose.covariance[static_cast<std::size_t>(6 * i + j)];
  const Eigen::Matrix3d cov = r * pc * r.transpose();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f.position_covariance[static_cast<std::size_t>(3 * i + j)] = cov(i, j);
  f.position_covariance_type = 3;  // known
  return f;
}

std::optional<Eigen::Isometry3d> NavSatTransform::world_from_cartesian() const { return world_from_cartesian_; }

}  // namespace ndtloc::runtime
