# tools: the executables: the `ndtloc` command line and the node processes (the runtime they share
# is runtime/).
add_subdirectory(nodes)

add_executable(ndtloc
  ndtloc/main.cpp
  ndtloc/cmd_align.cpp
  ndtloc/cmd_align2d.cpp
  ndtloc/cmd_sim_planar.cpp
  ndtloc/cmd_bag.cpp
  ndtloc/cmd_bag_dds.cpp
  ndtloc/cmd_localize.cpp
  ndtloc/cmd_fuse.cpp
  ndtloc/cmd_globalize.cpp
  ndtloc/cmd_map.cpp
  ndtloc/cmd_decode.cpp
  ndtloc/cmd_eval.cpp
  ndtloc/cmd_pcd.cpp
  ndtloc/cmd_replay.cpp
  ndtloc/cmd_run.cpp
  ndtloc/run_report.cpp
  ndtloc/cmd_sim.cpp
  ndtloc/cmd_sim_sequence.cpp
  ndtloc/cmd_topic.cpp
  ndtloc/cmd_view.cpp
  ndtloc/message_json.cpp
)
target_link_libraries(ndtloc PRIVATE ndtloc::viewer ndtloc::runtime ndtloc::sim ndtloc::transport ndtloc::drivers ndtloc::io ndtloc::core CLI11::CLI11
                                     nlohmann_json::nlohmann_json yaml-cpp)
