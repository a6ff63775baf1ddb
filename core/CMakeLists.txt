# core: point clouds, downsampling, NDT map and registration. Knows nothing of files, sockets or DDS.
add_library(ndtloc_core
  src/byte_buffer.cpp
  src/data_scale.cpp
  src/deskew.cpp
  src/error_ellipse.cpp
  src/fusion/chi_square.cpp
  src/fusion/ekf.cpp
  src/fusion/inputs.cpp
  src/fusion/kalman_steps.cpp
  src/fusion/motion_model.cpp
  src/fusion/state_estimator.cpp
  src/fusion/track_alignment.cpp
  src/fusion/ukf.cpp
  src/laser_scan.cpp
  src/line_search.cpp
  src/global_search.cpp
  src/localizer.cpp
  src/relocalization_search.cpp
  src/ndt_2d.cpp
  src/ndt_map.cpp
  src/ndt_map_2d.cpp
  src/ndt_pyramid.cpp
  src/map_accumulator.cpp
  src/match_covariance.cpp
  src/match_quality.cpp
  src/occupancy_grid.cpp
  src/odometry.cpp
  src/packed_cloud.cpp
  src/ndt_registration.cpp
  src/ndt_score_kernel_baseline.cpp
  src/ndt_score.cpp
  src/point_cloud.cpp
  src/prediction_uncertainty.cpp
  src/pose.cpp
  src/pose_instability.cpp
  src/running_statistics.cpp
  src/score_grid.cpp
  src/simd.cpp
  src/thread_priority.cpp
  src/trajectory.cpp
  src/transform_buffer.cpp
  src/voxel_grid.cpp
  src/voxel_sort.cpp
)
add_library(ndtloc::core ALIAS ndtloc_core)
target_include_directories(ndtloc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_core PUBLIC Eigen3::Eigen TBB::tbb)

# The score kernel's clamp only vectorizes when FP compares may be assumed not to trap (we never unmask
# FP exceptions); every copy gets the same flags so that only the instruction set differs.
set_source_files_properties(src/ndt_score_kernel_baseline.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")

# The NDT score kernel again for AVX2+FMA and AVX-512, picked at run time (core/simd.hpp): the
# binary stays baseline x86-64 and runs on any of them. (With NDTLOC_NATIVE the baseline copy is
# already built for this CPU, and Eigen's alignment there differs from the copies' 16 bytes.)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND NOT NDTLOC_NATIVE)
  target_sources(ndtloc_core PRIVATE src/ndt_score_kernel_avx2.cpp src/ndt_score_kernel_avx512.cpp)
  set_source_files_properties(src/ndt_score_kernel_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-trapping-math;-mavx2;-mfma" COMPILE_DEFINITIONS EIGEN_MAX_STATIC_ALIGN_BYTES=16)
  set_source_files_properties(src/ndt_score_kernel_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-trapping-math;-mavx512f;-mavx512dq;-mavx512vl;-mavx2;-mfma;-mprefer-vector-width=512"
    COMPILE_DEFINITIONS EIGEN_MAX_STATIC_ALIGN_BYTES=16)
  target_compile_definitions(ndtloc_core PRIVATE NDTLOC_X86_KERNELS)
endif()
