#include "ndtloc/core/map_accumulator.hpp"

namespace ndtloc {

namespace {
VoxelGridOptions leaf_options(double leaf) {
  VoxelGridOptions o;
  o.leaf = Eigen::Vector3d::Constant(leaf);
  return o;
}
}  // namespace

MapAccumulator::MapAccumulator(double leaf) : grid_(leaf_options(leaf)) {}

void MapAccumulator::add(PointView scan, const Eigen::Isometry3d& pose) {
  const Eigen::Isometry3f p = pose.cast<float>();
  moved_.clear();
  moved_.reserve(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.finite(i)) moved_.push_back(p * scan[i]);
  // Each scan merged on its own first (it is dense near the sensor), then appended.
  grid_.filter(PointView(moved_), merged_);
  map_.insert(map_.end(), merged_.begin(), merged_.end());
  ++scans_;
  if (map_.size() > std::max<std::size_t>(2 * merged_size_, 1u << 20)) merge();
}

void MapAccumulator::merge() {
  grid_.filter(PointView(map_), merged_);
  map_.swap(merged_);
  merged_size_ = map_.size();
}

std::vector<Eigen::Vector3f> MapAccumulator::points() {
  merge();
  return map_;
}

}  // namespace ndtloc
