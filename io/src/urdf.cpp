#include "ndtloc/io/urdf.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ndtloc::io {
namespace {

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw std::runtime_error(source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

// "x y z": three numbers separated by white space.
Eigen::Vector3d three_numbers(const tinyxml2::XMLElement& e, const char* attribute, const std::string& source) {
  const char* text = e.Attribute(attribute);
  if (!text) return Eigen::Vector3d::Zero();  // URDF's default
  std::istringstream in(text);
  Eigen::Vector3d v;
  std::string rest;
  if (!(in >> v.x() >> v.y() >> v.z()) || (in >> rest) || !v.allFinite())
    fail(source, e.GetLineNum(), std::string("<") + e.Name() + " " + attribute + "=\"" + text + "\"> is not three numbers");
  return v;
}

std::string required(const tinyxml2::XMLElement& e, const char* attribute, const std::string& what,
                     const std::string& source) {
  const char* text = e.Attribute(attribute);
  if (!text || !*text) fail(source, e.GetLineNum(), what + " has no " + attribute);
  return text;
}

}  // namespace

Urdf parse_urdf(std::string_view xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    fail(source, doc.ErrorLineNum(), std::string("not XML (") + doc.ErrorName() + ")");
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) fail(source, 0, "no <robot> element: not a URDF");
  Urdf out;
  if (const char* name = robot->Attribute("name")) out.name = name;
  for (auto* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link"))
    out.links.push_back(required(*link, "name", "a <link>", source));
  static constexpr std::string_view kTypes[] = {"fixed", "revolute", "continuous", "prismatic", "floating", "planar"};
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    UrdfJoint joint;
    joint.name = required(*j, "name", "a <joint>", source);
    const std::string what = "joint '" + joint.name + "'";
    joint.type = required(*j, "type", what, source);
    if (std::find(std::begin(kTypes), std::end(kTypes), joint.type) == std::end(kTypes))
      fail(source, j->GetLineNum(), what + " has an unknown type '" + joint.type + "'");
    const auto* parent = j->FirstChildElement("parent");
    const auto* child = j->FirstChildElement("child");
    if (!parent || !child) fail(source, j->GetLineNum(), what + " needs a <parent link> and a <child link>");
    joint.parent = required(*parent, "link", what + "'s <parent>", source);
    joint.child = required(*child, "link", what + "'s <child>", source);
    for (const std::string* link : {&joint.parent, &joint.child})
      if (std::find(out.links.begin(), out.links.end(), *link) == out.links.end())
        fail(source, j->GetLineNum(), what + " names link '" + *link + "', which no <link> declares");
    if (const auto* origin = j->FirstChildElement("origin")) {
      const Eigen::Vector3d xyz = three_numbers(*origin, "xyz", source), rpy = three_numbers(*origin, "rpy", source);
      // URDF's rpy: rotations about the fixed axes X, then Y, then Z.
      joint.parent_from_child.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                             .toRotationMatrix();
      joint.parent_from_child.translation() = xyz;
    }
    out.joints.push_back(std::move(joint));
  }
  return out;
}

Urdf read_urdf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, 0, "cannot open the robot description");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_urdf(text.str(), path);
}

void write_urdf(const std::string& path, const Urdf& urdf) {
  std::ofstream out(path);
  if (!out) fail(path, 0, "cannot write the robot description");
  char number[160];
  out << "<?xml version=\"1.0\"?>\n<robot name=\"" << urdf.name << "\">\n";
  for (const auto& link : urdf.links) out << "  <link name=\"" << link << "\"/>\n";
  for (const auto& j : urdf.joints) {
    // R = Rz(yaw) Ry(pitch) Rx(roll) read back off the matrix.
    const Eigen::Matrix3d& r = j.parent_from_child.linear();
    const Eigen::Vector3d& t = j.parent_from_child.translation();
    std::snprintf(number, sizeof number, "xyz=\"%.9g %.9g %.9g\" rpy=\"%.12g %.12g %.12g\"", t.x(), t.y(), t.z(),
                  std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)), std::atan2(r(1, 0), r(0, 0)));
    out << "  <joint name=\"" << j.name << "\" type=\"" << j.type << "\">\n    <parent link=\"" << j.parent
        << "\"/>\n    <child link=\"" << j.child << "\"/>\n    <origin " << number << "/>\n  </joint>\n";
  }
  out << "</robot>\n";
  if (!out) fail(path, 0, "cannot write the robot description");
}

std::vector<UrdfJoint> fixed_joints(const Urdf& urdf) {
  std::vector<UrdfJoint> out;
  std::copy_if(urdf.joints.begin(), urdf.joints.end(), std::back_inserter(out),
               [](const UrdfJoint& j) { return j.type == "fixed"; });
  return out;
}

}  // namespace ndtloc::io
