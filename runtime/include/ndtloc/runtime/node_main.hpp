// What every pipeline node process does around its work: read `--params-file F` (also after
// `--ros-args`, as `ros2 run` passes it), stop on SIGINT/SIGTERM, make its DDS participant under its
// node name, and turn an error into one line on stderr and exit status 1.
#pragma once

#include <functional>
#include <string>

#include "ndtloc/runtime/ros_parameters.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

using NodeBody = std::function<void(const RosParameters& params, transport::Participant& participant)>;
// `-r __node:=NAME` (after --ros-args, as ros2 run and launch files pass it) renames the node;
// `-r /from:=/to` remaps a topic. When the
// file has no section for the node's name, `fallback` (if given) picks one from the file, or "".
using SectionFallback = std::function<std::string(const std::string& file)>;
int node_main(int argc, char** argv, const std::string& node_name, const std::string& description, const NodeBody& body,
              const SectionFallback& fallback = {});

// Sleeps in short steps until SIGINT/SIGTERM (or `seconds` when positive).
void spin(double seconds = 0);

}  // namespace ndtloc::runtime
