// A fixed transform as static_transform_publisher (and `ndtloc static-tf`, `ndtloc fuse --static-tf`)
// take it on a command line, frames named as tf2 names them.
#pragma once

#include <string>

#include <Eigen/Geometry>

namespace ndtloc::runtime {

struct StaticTransform {
  std::string parent, child;
  Eigen::Isometry3d parent_from_child = Eigen::Isometry3d::Identity();
};
// "x y z roll pitch yaw parent child" or "x y z qx qy qz qw parent child" (static_transform_publisher's
// two forms). Throws std::invalid_argument naming what is wrong.
StaticTransform parse_static_transform(const std::string& text);

}  // namespace ndtloc::runtime
