# runtime: what the daemon and the node processes run (scan sources, configuration, the matching
# session and its DDS outputs). Uses every layer; used by tools/ (`ndtloc run` and the nodes).
add_library(ndtloc_runtime
  src/daemon.cpp
  src/daemon_fusion.cpp
  src/laser_scan_subscription.cpp
  src/localization_publisher.cpp
  src/matcher_diagnostics.cpp
  src/matcher_session.cpp
  src/tile_loader.cpp
  src/map_service.cpp
  src/background_search.cpp
  src/bag_player.cpp
  src/node_main.cpp
  src/packet_source.cpp
  src/recorded_source.cpp
  src/ros_parameters.cpp
  src/fusion_config.cpp
  src/fusion_session.cpp
  src/fusion_messages.cpp
  src/fusion_node.cpp
  src/fusion_publisher.cpp
  src/navsat_transform.cpp
  src/map_datum.cpp
  src/gnss_start.cpp
  src/recorded_fusion.cpp
  src/run_config.cpp
  src/sensor_scan.cpp
  src/static_transform.cpp
  src/stop_signal.cpp
  src/twist_subscription.cpp
)
add_library(ndtloc::runtime ALIAS ndtloc_runtime)
target_include_directories(ndtloc_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# GeographicLib (Debian libgeographiclib-dev) for navsat_transform's UTM and local ENU conversions.
find_library(GEOGRAPHICLIB_LIBRARY NAMES GeographicLib REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE GeographicLib/UTMUPS.hpp REQUIRED)
target_link_libraries(ndtloc_runtime PUBLIC ndtloc::viewer ndtloc::transport ndtloc::drivers ndtloc::io ndtloc::core
                                      PRIVATE yaml-cpp ${GEOGRAPHICLIB_LIBRARY})
target_include_directories(ndtloc_runtime SYSTEM PRIVATE ${GEOGRAPHICLIB_INCLUDE})
