#include "test_support.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include <unistd.h>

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

}  // namespace ndtloc::testing
