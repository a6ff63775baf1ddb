#include "ndtloc/pipeline/odometry_csv.hpp"
#include "ndtloc/pipeline/sensor_scan.hpp"

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace ndtloc::pipeline {

// t,speed,yaw_rate rows after a header line.
std::vector<OdometrySample> read_odometry_samples(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<OdometrySample> samples;
  std::string line;
  std::getline(in, line);
  for (std::size_t row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    OdometrySample s;
    char c1 = 0, c2 = 0;
    std::istringstream f(line);
    if (!(f >> s.t >> c1 >> s.speed >> c2 >> s.yaw_rate) || c1 != ',' || c2 != ',')
      throw std::runtime_error(path + ": line " + std::to_string(row) + " is not t,speed,yaw_rate");
    samples.push_back(s);
  }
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
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  TwistBuffer buffer(std::numeric_limits<double>::infinity());
  std::string line;
  std::getline(in, line);
  for (std::size_t row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    double v[7];
    std::istringstream f(line);
    bool ok = static_cast<bool>(f >> v[0]);
    for (int i = 1; i < 7 && ok; ++i) {
      char comma = 0;
      ok = (f >> comma >> v[i]) && comma == ',';
    }
    if (!ok) throw std::runtime_error(path + ": line " + std::to_string(row) + " is not t,wx,wy,wz,ax,ay,az");
    Twist w;
    w.angular = Eigen::Vector3d(v[1], v[2], v[3]);
    buffer.add(as_message_time(v[0]), w);
  }
  return buffer;
}

}  // namespace ndtloc::pipeline
