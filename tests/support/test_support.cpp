#include "test_support.hpp"

#include <Eigen/Geometry>

#include "ndtloc/core/voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

namespace ndtloc::testing {

std::optional<std::filesystem::path> shared_data() {
  std::filesystem::path p;
  if (const char* env = std::getenv("NDTLOC_SHARED_DATA"); env != nullptr && *env != 0)
    p = env;
  else
    p = std::filesystem::path(NDTLOC_SOURCE_DIR) / ".." / "shared" / "data";
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return std::filesystem::canonical(p, ec);
  return std::nullopt;
}

TempDir::TempDir() {
  std::string templ = (std::filesystem::temp_directory_path() / "ndtloc-test-XXXXXX").string();
  if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

PointCloud make_xyzi_cloud(std::size_t points, std::uint32_t seed) {
  PointCloud cloud({{"x", ScalarType::Float32, 1},
                    {"y", ScalarType::Float32, 1},
                    {"z", ScalarType::Float32, 1},
                    {"intensity", ScalarType::Float32, 1}},
                   points);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-100.f, 100.f), z(-2.f, 20.f), in(0.f, 255.f);
  auto xs = cloud.column<float>("x"), ys = cloud.column<float>("y"), zs = cloud.column<float>("z"),
       is = cloud.column<float>("intensity");
  for (std::size_t i = 0; i < points; ++i) {
    xs[i] = xy(rng);
    ys[i] = xy(rng);
    zs[i] = z(rng);
    is[i] = std::round(in(rng));
  }
  return cloud;
}

PointCloud make_all_types_cloud(std::size_t width, std::size_t height, std::uint32_t seed, bool with_non_finite) {
  PointCloud cloud({{"x", ScalarType::Float32, 1},
                    {"y", ScalarType::Float32, 1},
                    {"z", ScalarType::Float32, 1},
                    {"i8", ScalarType::Int8, 1},
                    {"u8", ScalarType::UInt8, 1},
                    {"i16", ScalarType::Int16, 1},
                    {"ring", ScalarType::UInt16, 1},
                    {"i32", ScalarType::Int32, 1},
                    {"rgb", ScalarType::UInt32, 1},
                    {"i64", ScalarType::Int64, 1},
                    {"u64", ScalarType::UInt64, 1},
                    {"time", ScalarType::Float64, 1},
                    {"normal", ScalarType::Float32, 3},
                    {"_", ScalarType::UInt8, 2}},
                   width, height);
  cloud.viewpoint = Viewpoint{{1.5, -2.25, 0.125}, {0.5, 0.5, -0.5, 0.5}};
  std::mt19937_64 rng(seed);
  // Random bits for every integer byte; floats drawn from wide ranges including tiny and huge values.
  for (std::size_t f = 0; f < cloud.fields().size(); ++f) {
    auto bytes = cloud.column_bytes(f);
    for (auto& b : bytes) b = static_cast<std::byte>(rng());
  }
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-30, 30);
  for (const char* name : {"x", "y", "z", "normal"})
    for (float& v : cloud.column<float>(name)) v = static_cast<float>(std::ldexp(u(rng), e(rng)));
  for (double& v : cloud.column<double>("time")) v = std::ldexp(u(rng), e(rng) * 10);
  if (with_non_finite && cloud.size() >= 8) {
    auto xs = cloud.column<float>("x"), ys = cloud.column<float>("y"), zs = cloud.column<float>("z");
    xs[1] = std::numeric_limits<float>::quiet_NaN();
    ys[3] = std::numeric_limits<float>::infinity();
    zs[5] = -std::numeric_limits<float>::infinity();
    xs[7] = ys[7] = zs[7] = std::numeric_limits<float>::quiet_NaN();
  }
  return cloud;
}

namespace {

// xorshift64*: tiny, fast and the same everywhere (std:: distributions are implementation-defined).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  std::uint64_t next() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return s_ * 0x2545F4914F6CDD1Dull;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1p-53; }

 private:
  std::uint64_t s_;
};

struct Sampler {
  std::vector<float> x, y, z, intensity;
  Rng rng{2026};
  void add(double px, double py, double pz, double in) {
    x.push_back(static_cast<float>(px));
    y.push_back(static_cast<float>(py));
    z.push_back(static_cast<float>(pz));
    intensity.push_back(static_cast<float>(in + rng.uniform(-5, 5)));
  }
  // Points on the rectangle origin + s*u + t*v, s, t in [0, 1], about `spacing` apart, jittered.
  void rect(const double o[3], const double u[3], const double v[3], double spacing, double in) {
    const double lu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const double lv = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const int nu = std::max(1, static_cast<int>(lu / spacing)), nv = std::max(1, static_cast<int>(lv / spacing));
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        const double s = (i + rng.uniform(0, 1)) / nu, t = (j + rng.uniform(0, 1)) / nv;
        add(o[0] + s * u[0] + t * v[0], o[1] + s * u[1] + t * v[1], o[2] + s * u[2] + t * v[2], in);
      }
  }
  // An axis-aligned box standing on z0: four walls and a roof.
  void box(double x0, double y0, double z0, double dx, double dy, double h, double spacing, double in) {
    const double ex[3] = {dx, 0, 0}, ey[3] = {0, dy, 0}, ez[3] = {0, 0, h};
    const double a[3] = {x0, y0, z0}, b[3] = {x0 + dx, y0, z0}, c[3] = {x0, y0 + dy, z0}, top[3] = {x0, y0, z0 + h};
    rect(a, ex, ez, spacing, in);
    rect(c, ex, ez, spacing, in);
    rect(a, ey, ez, spacing, in);
    rect(b, ey, ez, spacing, in);
    rect(top, ex, ey, spacing, in + 10);
  }
};

double ground_z(double x, double y) { return 0.02 * x + 0.01 * y; }

}  // namespace

PointCloud make_town_block_cloud() {
  Sampler s;
  const double half = 60.0;
  for (double gx = -half; gx < half; gx += 0.4)
    for (double gy = -half; gy < half; gy += 0.4) {
      const double x = gx + s.rng.uniform(0, 0.4), y = gy + s.rng.uniform(0, 0.4);
      s.add(x, y, ground_z(x, y) + s.rng.uniform(-0.02, 0.02), 20);
    }
  // Buildings on a loose grid, leaving streets between them; sizes and heights vary.
  for (int bx = 0; bx < 4; ++bx)
    for (int by = 0; by < 4; ++by) {
      if ((bx + 2 * by) % 5 == 0) continue;  // some lots stay empty
      const double x0 = -55 + 28 * bx + s.rng.uniform(0, 4), y0 = -55 + 28 * by + s.rng.uniform(0, 4);
      const double dx = s.rng.uniform(8, 18), dy = s.rng.uniform(8, 18), h = s.rng.uniform(4, 15);
      s.box(x0, y0, ground_z(x0, y0) - 0.2, dx, dy, h, 0.4, 80);
    }
  // Poles and signs along the streets.
  for (int k = 0; k < 24; ++k) {
    const double x = -58 + 5 * k, y = (k % 2 == 0) ? -29.5 : 26.5;
    s.box(x, y, ground_z(x, y), 0.25, 0.25, 5.0 + (k % 3), 0.08, 150);
  }
  PointCloud cloud({{"x", ScalarType::Float32, 1},
                    {"y", ScalarType::Float32, 1},
                    {"z", ScalarType::Float32, 1},
                    {"intensity", ScalarType::Float32, 1}},
                   s.x.size());
  std::copy(s.x.begin(), s.x.end(), cloud.column<float>("x").begin());
  std::copy(s.y.begin(), s.y.end(), cloud.column<float>("y").begin());
  std::copy(s.z.begin(), s.z.end(), cloud.column<float>("z").begin());
  std::copy(s.intensity.begin(), s.intensity.end(), cloud.column<float>("intensity").begin());
  return cloud;
}

std::array<double, 6> demo_scan_pose() { return {4.0, -6.0, 0.1, 0.5 * M_PI / 180, -0.3 * M_PI / 180, 30 * M_PI / 180}; }

PointCloud make_town_block_scan() {
  const PointCloud map = make_town_block_cloud();
  const auto pose = demo_scan_pose();
  const Eigen::Isometry3d sensor_to_map =
      Eigen::Translation3d(pose[0], pose[1], pose[2]) * Eigen::AngleAxisd(pose[3], Eigen::Vector3d::UnitX()) *
      Eigen::AngleAxisd(pose[4], Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pose[5], Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d map_to_sensor = sensor_to_map.inverse();
  const auto x = map.column<float>("x"), y = map.column<float>("y"), z = map.column<float>("z");
  Rng rng(7);
  std::vector<Eigen::Vector3f> seen;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3d p = map_to_sensor * Eigen::Vector3d(x[i], y[i], z[i]);
    const double range = p.norm();
    if (range > 35.0 || range < 1.0) continue;
    seen.push_back((p * (1.0 + rng.uniform(-0.01, 0.01) / range)).cast<float>());  // +-1 cm along the ray
  }
  VoxelGridOptions o;
  o.leaf = Eigen::Vector3d::Constant(0.2);
  const std::vector<Eigen::Vector3f> thinned = voxel_grid(seen, o);
  PointCloud scan({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1}},
                  thinned.size());
  auto sx = scan.column<float>("x"), sy = scan.column<float>("y"), sz = scan.column<float>("z");
  for (std::size_t i = 0; i < thinned.size(); ++i) sx[i] = thinned[i].x(), sy[i] = thinned[i].y(), sz[i] = thinned[i].z();
  return scan;
}

CommandResult run_command(const std::string& command) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  CommandResult r;
  if (!p) return r;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

int test_domain_id() {
  // A domain from the pid alone was shared by two concurrent tests about once a CI run (pid % 200
  // of ~100 overlapping DDS tests), and one heard the other's /odometry/filtered. Each process now
  // holds an flock on its domain's file for its lifetime (released by the kernel when it exits,
  // however it exits), starting from its pid's domain and taking the next free one.
  static const int id = [] {
    constexpr int first = 20, count = 200;
    const int start = static_cast<int>(getpid() % count);
    for (int k = 0; k < count; ++k) {
      const int domain = first + (start + k) % count;
      const std::string path = "/tmp/ndtloc-test-domain-" + std::to_string(domain) + ".lock";
      const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return domain;  // fd kept open: the lock lives with us
      ::close(fd);
    }
    return first + start;  // every domain taken: share one, as before
  }();
  return id;
}

}  // namespace ndtloc::testing
