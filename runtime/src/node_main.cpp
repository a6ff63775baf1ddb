#include "ndtloc/runtime/node_main.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include "ndtloc/runtime/stop_signal.hpp"

namespace ndtloc::runtime {

int node_main(int argc, char** argv, const std::string& default_name, const std::string& description, const NodeBody& body,
              const SectionFallback& fallback) {
  std::string params, node_name = default_name;
  std::vector<std::pair<std::string, std::string>> remaps;  // topics, `-r from:=to`
  for (int i = 1; i < argc; ++i) {
    if ((std::strcmp(argv[i], "--params-file") == 0) && i + 1 < argc) params = argv[++i];
    else if (std::strcmp(argv[i], "--ros-args") == 0) continue;
    else if ((std::strcmp(argv[i], "-r") == 0 || std::strcmp(argv[i], "--remap") == 0) && i + 1 < argc &&
             std::strncmp(argv[i + 1], "__node:=", 8) == 0)
      node_name = argv[++i] + 8;
    else if ((std::strcmp(argv[i], "-r") == 0 || std::strcmp(argv[i], "--remap") == 0) && i + 1 < argc &&
             std::strstr(argv[i + 1], ":=")) {
      const std::string r = argv[++i];
      const std::size_t at = r.find(":=");
      remaps.emplace_back(r.substr(0, at), r.substr(at + 2));
    }
    else if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf("%s: %s\nusage: %s --params-file FILE  (ROS 2 parameter file, section '%s: ros__parameters:')\n",
                  node_name.c_str(), description.c_str(), node_name.c_str(), node_name.c_str());
      return 0;
    } else {
      std::fprintf(stderr, "%s: unknown argument '%s' (usage: %s --params-file FILE)\n", node_name.c_str(), argv[i],
                   node_name.c_str());
      return 2;
    }
  }
  if (params.empty()) {
    std::fprintf(stderr, "%s: --params-file FILE is required\n", node_name.c_str());
    return 2;
  }
  install_stop_handlers();
  try {
    std::string section = node_name;
    const std::vector<std::string> sections = fallback ? RosParameters::nodes(params) : std::vector<std::string>{};
    if (fallback && std::find(sections.begin(), sections.end(), section) == sections.end() &&
        std::find(sections.begin(), sections.end(), "/" + section) == sections.end()) {
      const std::string picked = fallback(params);
      if (!picked.empty()) section = picked;
    }
    const RosParameters p(params, section);
    transport::ParticipantOptions options = transport::ParticipantOptions::from_environment(node_name);
    options.remaps = remaps;
    if (const std::string w = transport::socket_buffer_warning(options); !w.empty())
      std::fprintf(stderr, "%s: %s\n", node_name.c_str(), w.c_str());
    transport::Participant participant(options);
    body(p, participant);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", node_name.c_str(), e.what());
    return 1;
  }
  return 0;
}

void spin(double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop_requested() && (seconds <= 0 || std::chrono::steady_clock::now() < until))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

}  // namespace ndtloc::runtime
