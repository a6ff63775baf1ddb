#include "bench_support.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <utility>

#include <unistd.h>

#include "ndtloc/core/voxel_grid.hpp"
#include "test_support.hpp"

namespace ndtloc::bench {
namespace {

struct Scratch {
  std::filesystem::path dir;
  Scratch() {
    const char* env = std::getenv("NDTLOC_BENCH_DIR");
    const std::filesystem::path base = env && *env ? std::filesystem::path(env) : std::filesystem::temp_directory_path();
    dir = base / ("ndtloc-bench-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

}  // namespace

const std::filesystem::path& scratch_dir() {
  static Scratch scratch;
  return scratch.dir;
}

std::string count_label(std::size_t points) {
  if (points >= 1000000 && points % 1000000 == 0) return std::to_string(points / 1000000) + "M";
  if (points >= 1000 && points % 1000 == 0) return std::to_string(points / 1000) + "k";
  return std::to_string(points);
}

const std::string& generated_pcd(std::size_t points, io::PcdData data) {
  static std::mutex mutex;
  static std::map<std::pair<std::size_t, io::PcdData>, std::string> files;
  std::lock_guard lock(mutex);
  auto& path = files[{points, data}];
  if (path.empty()) {
    path = (scratch_dir() / ("xyzi_" + count_label(points) + "_" + std::string(io::to_string(data)) + ".pcd")).string();
    io::write_pcd(path, testing::make_xyzi_cloud(points, 42), data);
  }
  return path;
}

const NdtPair* ndt_pair() {
  static const std::unique_ptr<NdtPair> pair = []() -> std::unique_ptr<NdtPair> {
    const auto data = testing::shared_data();
    if (!data || !std::filesystem::exists(*data / "pcd/ndt-pair/251370668.pcd")) return nullptr;
    const auto dir = *data / "pcd/ndt-pair";
    auto p = std::make_unique<NdtPair>();
    p->target_cloud = io::read_pcd((dir / "251370668.pcd").string());
    VoxelGridOptions o;
    o.leaf = Eigen::Vector3d::Constant(0.1);
    p->target = voxel_grid(finite_points(p->target_cloud), o);
    p->source = voxel_grid(finite_points(io::read_pcd((dir / "251371071.pcd").string())), o);
    std::ifstream in(dir / "relative_fast_gicp.txt");
    for (int i = 0; i < 16; ++i) in >> p->reference.matrix()(i / 4, i % 4);
    return p;
  }();
  return pair.get();
}

}  // namespace ndtloc::bench
