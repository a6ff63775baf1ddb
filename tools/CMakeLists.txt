# tools: the `ndtloc` command line and the pipeline (the daemon's stages, in pipeline/).
add_subdirectory(pipeline)
add_subdirectory(nodes)

add_executable(ndtloc
  ndtloc/main.cpp
  ndtloc/cmd_align.cpp
  ndtloc/cmd_decode.cpp
  ndtloc/cmd_eval.cpp
  ndtloc/cmd_pcd.cpp
  ndtloc/cmd_replay.cpp
  ndtloc/cmd_run.cpp
  ndtloc/cmd_sim.cpp
  ndtloc/cmd_topic.cpp
  ndtloc/message_json.cpp
)
target_link_libraries(ndtloc PRIVATE ndtloc::pipeline ndtloc::sim ndtloc::transport ndtloc::drivers ndtloc::io ndtloc::core CLI11::CLI11
                                     nlohmann_json::nlohmann_json yaml-cpp)
