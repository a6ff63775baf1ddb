# sim: a LiDAR world simulator with ground truth (worlds, ray casting, map sampling, drives and
# sensors), and the packet encoders the drives write (test and demo infrastructure: not in the
# production drivers). Depends on core and drivers (the decoders' tables).
add_library(ndtloc_sim
  src/gnss.cpp
  src/inertial.cpp
  src/map_sampling.cpp
  src/ouster_encoder.cpp
  src/ouster_sim.cpp
  src/planar_lidar.cpp
  src/raycast.cpp
  src/route.cpp
  src/static_scan.cpp
  src/velodyne_encoder.cpp
  src/velodyne_sim.cpp
  src/world.cpp
)
add_library(ndtloc::sim ALIAS ndtloc_sim)
target_include_directories(ndtloc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_sim PUBLIC ndtloc::core ndtloc::drivers PRIVATE yaml-cpp TBB::tbb)
