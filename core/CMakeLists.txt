# core: point clouds, downsampling, NDT map and registration. Knows nothing of files, sockets or DDS.
add_library(ndtloc_core
  src/byte_buffer.cpp
  src/point_cloud.cpp
)
add_library(ndtloc::core ALIAS ndtloc_core)
target_include_directories(ndtloc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_core PUBLIC Eigen3::Eigen TBB::tbb)
