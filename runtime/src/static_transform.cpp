#include "ndtloc/runtime/static_transform.hpp"

#include <sstream>
#include <stdexcept>
#include <vector>

#include "ndtloc/core/fusion/inputs.hpp"
#include "ndtloc/runtime/fusion_session.hpp"

namespace ndtloc::runtime {
namespace {

double parse_number(const std::string& s) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
  }
  if (used == 0 || used != s.size()) throw std::invalid_argument("'" + s + "' is not a number");
  return v;
}

}  // namespace

StaticTransform parse_static_transform(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  if (w.size() != 8 && w.size() != 9)
    throw std::invalid_argument("static transform '" + text +
                                "': needs 'x y z roll pitch yaw parent child' or 'x y z qx qy qz qw parent child'");
  std::vector<double> v;
  for (std::size_t i = 0; i + 2 < w.size(); ++i) v.push_back(parse_number(w[i]));
  StaticTransform t;
  t.parent = tf_frame(w[w.size() - 2]);
  t.child = tf_frame(w[w.size() - 1]);
  if (t.parent == t.child) throw std::invalid_argument("static transform '" + text + "': parent and child are the same frame");
  t.parent_from_child.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  if (v.size() == 6) {
    t.parent_from_child.linear() = fusion::from_rpy(v[3], v[4], v[5]);
  } else {
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (q.norm() < 1e-9) throw std::invalid_argument("static transform '" + text + "': the quaternion is zero");
    t.parent_from_child.linear() = q.normalized().toRotationMatrix();
  }
  return t;
}

}  // namespace ndtloc::runtime
