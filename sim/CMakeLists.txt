# sim: a LiDAR world simulator with ground truth (worlds, ray casting, map sampling, drives and
# sensors). Depends on core and drivers (the packet encoders).
add_library(ndtloc_sim
  src/inertial.cpp
  src/map_sampling.cpp
  src/ouster_sim.cpp
  src/raycast.cpp
  src/route.cpp
  src/velodyne_sim.cpp
  src/world.cpp
)
add_library(ndtloc::sim ALIAS ndtloc_sim)
target_include_directories(ndtloc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_sim PUBLIC ndtloc::core ndtloc::drivers PRIVATE yaml-cpp TBB::tbb)
