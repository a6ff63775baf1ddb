# pipeline: the localization daemon's stages (scan sources, configuration, the matcher loop and its
# DDS outputs). Uses every layer; used by the `ndtloc run` command and the node processes.
add_library(ndtloc_pipeline
  src/daemon.cpp
  src/localization_publisher.cpp
  src/node_main.cpp
  src/odometry_csv.cpp
  src/packet_source.cpp
  src/ros_parameters.cpp
  src/run_config.cpp
  src/sensor_scan.cpp
  src/stop_signal.cpp
  src/twist_subscription.cpp
)
add_library(ndtloc::pipeline ALIAS ndtloc_pipeline)
target_include_directories(ndtloc_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_pipeline PUBLIC ndtloc::transport ndtloc::drivers ndtloc::io ndtloc::core
                                      PRIVATE yaml-cpp)
