# drivers: native LiDAR decoders and scan assembly. Depends on core (and io for captures).
add_library(ndtloc_drivers
  src/ouster.cpp
  src/ouster_metadata.cpp
  src/scan_assembler.cpp
  src/scan_decoder.cpp
  src/udp.cpp
  src/velodyne.cpp
  src/velodyne_calibration.cpp
  src/velodyne_models.cpp
  src/velodyne_position.cpp
)
add_library(ndtloc::drivers ALIAS ndtloc_drivers)
target_include_directories(ndtloc_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(ndtloc_drivers PUBLIC ndtloc::core Threads::Threads PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
