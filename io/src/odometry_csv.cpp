#include "ndtloc/io/odometry_csv.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ndtloc/core/stamp.hpp"

namespace ndtloc::io {
namespace {

// Calls row(values) for each line after the header: N comma-separated numbers. Throws naming the
// file, the line and the columns (`what`) when a line is not that.
template <std::size_t N, class Row>
void read_csv_rows(const std::string& path, const char* what, Row&& row) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::array<double, N> v{};
    std::istringstream f(line);
    bool ok = static_cast<bool>(f >> v[0]);
    for (std::size_t i = 1; i < N && ok; ++i) {
      char comma = 0;
      ok = (f >> comma >> v[i]) && comma == ',';
    }
    if (!ok) throw std::runtime_error(path + ": line " + std::to_string(number) + " is not " + what);
    try {
      row(v);
    } catch (const std::invalid_argument& e) {  // a value out of its range
      throw std::runtime_error(path + ": line " + std::to_string(number) + ": " + e.what());
    }
  }
}

}  // namespace

std::vector<OdometrySample> read_odometry_samples(const std::string& path) {
  std::vector<OdometrySample> samples;
  read_csv_rows<3>(path, "t,speed,yaw_rate", [&](const std::array<double, 3>& v) {
    samples.push_back({v[0], v[1], v[2]});
  });
  return samples;
}

TwistBuffer read_odometry_csv(const std::string& path) {
  TwistBuffer buffer(std::numeric_limits<double>::infinity());
  for (auto s : read_odometry_samples(path)) {
    s.t = as_message_time(s.t);
    buffer.add(s);
  }
  return buffer;
}

std::vector<ImuRow> read_imu_samples(const std::string& path) {
  std::vector<ImuRow> rows;
  read_csv_rows<7>(path, "t,wx,wy,wz,ax,ay,az", [&](const std::array<double, 7>& v) {
    rows.push_back({v[0], Eigen::Vector3d(v[1], v[2], v[3]), Eigen::Vector3d(v[4], v[5], v[6])});
  });
  return rows;
}

TwistBuffer read_imu_csv(const std::string& path) {
  TwistBuffer buffer(std::numeric_limits<double>::infinity());
  for (const ImuRow& r : read_imu_samples(path)) {
    Twist w;
    w.angular = r.angular_velocity;
    buffer.add(as_message_time(r.t), w);
  }
  return buffer;
}

std::vector<msg::Odometry> read_odometry_messages(const std::string& path, const std::string& odom_frame,
                                                  const std::string& base_frame, const CsvStddev& sd) {
  std::vector<msg::Odometry> out;
  const double s2 = sd.speed * sd.speed, r2 = sd.yaw_rate * sd.yaw_rate;
  for (const OdometrySample& s : read_odometry_samples(path)) {
    msg::Odometry m;
    m.header.stamp_ns = to_ns(s.t);
    m.header.frame_id = odom_frame;
    m.child_frame_id = base_frame;
    m.pose.covariance.fill(0);
    for (int i = 0; i < 6; ++i) m.pose.covariance[i * 7] = 1e6;  // no pose: nothing to fuse
    m.twist.linear = Eigen::Vector3d(s.speed, 0, 0);
    m.twist.angular = Eigen::Vector3d(0, 0, s.yaw_rate);
    m.twist.covariance.fill(0);
    for (int i = 0; i < 3; ++i) m.twist.covariance[i * 7] = s2, m.twist.covariance[(i + 3) * 7] = r2;
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<msg::Imu> read_imu_messages(const std::string& path, const std::string& frame, const CsvStddev& sd) {
  std::vector<msg::Imu> out;
  const double g2 = sd.gyro * sd.gyro, a2 = sd.accel * sd.accel;
  for (const ImuRow& r : read_imu_samples(path)) {
    msg::Imu m;
    m.header.stamp_ns = to_ns(r.t);
    m.header.frame_id = frame;
    m.orientation_covariance = {-1, 0, 0, 0, 0, 0, 0, 0, 0};
    m.angular_velocity = r.angular_velocity;
    m.angular_velocity_covariance = {g2, 0, 0, 0, g2, 0, 0, 0, g2};
    m.linear_acceleration = r.linear_acceleration;
    m.linear_acceleration_covariance = {a2, 0, 0, 0, a2, 0, 0, 0, a2};
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<msg::NavSatFix> read_gnss_csv(const std::string& path, const std::string& frame_id) {
  std::vector<msg::NavSatFix> fixes;
  read_csv_rows<9>(path, "t,latitude,longitude,altitude,status,variance_east,variance_north,variance_up,multipath",
                   [&](const std::array<double, 9>& v) {
                     msg::NavSatFix f;
                     f.header.stamp_ns = to_ns(as_message_time(v[0]));
                     f.header.frame_id = frame_id;
                     f.latitude = v[1], f.longitude = v[2], f.altitude = v[3];
                     // NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS (a cast of anything else is undefined)
                     if (!(v[4] >= -1 && v[4] <= 2 && v[4] == std::floor(v[4])))
                       throw std::invalid_argument("status " + std::to_string(v[4]) +
                                                   " is not -1 (no fix), 0 (fix), 1 (SBAS) or 2 (GBAS)");
                     f.status = static_cast<std::int8_t>(v[4]);
                     f.service = 1;  // GPS
                     f.position_covariance = {v[5], 0, 0, 0, v[6], 0, 0, 0, v[7]};
                     f.position_covariance_type = 2;  // COVARIANCE_TYPE_DIAGONAL_KNOWN
                     fixes.push_back(std::move(f));
                   });
  return fixes;
}

}  // namespace ndtloc::io
