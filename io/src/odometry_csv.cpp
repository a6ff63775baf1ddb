#include "ndtloc/io/odometry_csv.hpp"

#include <array>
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
    row(v);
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

TwistBuffer read_imu_csv(const std::string& path) {
  TwistBuffer buffer(std::numeric_limits<double>::infinity());
  read_csv_rows<7>(path, "t,wx,wy,wz,ax,ay,az", [&](const std::array<double, 7>& v) {
    Twist w;
    w.angular = Eigen::Vector3d(v[1], v[2], v[3]);
    buffer.add(as_message_time(v[0]), w);
  });
  return buffer;
}

}  // namespace ndtloc::io
