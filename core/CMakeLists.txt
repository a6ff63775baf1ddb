# core: point clouds, downsampling, NDT map and registration. Knows nothing of files, sockets or DDS.
add_library(ndtloc_core
  src/byte_buffer.cpp
  src/deskew.cpp
  src/line_search.cpp
  src/localizer.cpp
  src/ndt_map.cpp
  src/odometry.cpp
  src/ndt_registration.cpp
  src/ndt_score.cpp
  src/point_cloud.cpp
  src/pose.cpp
  src/running_statistics.cpp
  src/trajectory.cpp
  src/transform_buffer.cpp
  src/voxel_grid.cpp
  src/voxel_sort.cpp
)
add_library(ndtloc::core ALIAS ndtloc_core)
target_include_directories(ndtloc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_core PUBLIC Eigen3::Eigen TBB::tbb)
