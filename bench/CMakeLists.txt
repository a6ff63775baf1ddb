find_package(benchmark REQUIRED)

add_executable(ndtloc_bench
  main.cpp
  bench_support.cpp
  bench_bags.cpp
  bench_fusion.cpp
  bench_global_search.cpp
  bench_drivers.cpp
  bench_ndt.cpp
  bench_ndt_2d.cpp
  bench_pcd.cpp
  bench_maps.cpp
  bench_viewer.cpp
  bench_localization.cpp
  demo_drive.cpp
)
target_include_directories(ndtloc_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Boost 1.74 REQUIRED)  # the viewer benchmark's WebSocket clients (Beast)
target_link_libraries(ndtloc_bench PRIVATE ndtloc::viewer Boost::headers nlohmann_json::nlohmann_json ndtloc::runtime ndtloc::sim ndtloc::drivers ndtloc::io ndtloc::core ndtloc_testsupport
                                           benchmark::benchmark)
# The localization benchmarks simulate their drives with the command line, in the demo world.
target_compile_definitions(ndtloc_bench PRIVATE NDTLOC_CLI="$<TARGET_FILE:ndtloc>" NDTLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(ndtloc_bench ndtloc)

# Optional peers, measured in the same run: only with -DNDTLOC_PEERS=ON and when PCL is installed
# (scripts/install-deps.sh --peers). PCL never enters the product, only this executable.
if(NDTLOC_PEERS)
  # PCL's own CMake config drags in VTK (whose Debian export fails without MPI); the peers need only
  # pcl_common and pcl_io, so find those directly.
  find_path(PCL_PEER_INCLUDE pcl/io/pcd_io.h PATH_SUFFIXES pcl-1.15 pcl-1.14 pcl-1.13 pcl-1.12)
  find_library(PCL_PEER_COMMON pcl_common)
  find_library(PCL_PEER_IO pcl_io)
  find_library(PCL_PEER_FILTERS pcl_filters)
  find_library(PCL_PEER_REGISTRATION pcl_registration)
  find_library(PCL_PEER_KDTREE pcl_kdtree)
  find_library(PCL_PEER_SEARCH pcl_search)
  if(PCL_PEER_INCLUDE AND PCL_PEER_COMMON AND PCL_PEER_IO AND PCL_PEER_FILTERS AND PCL_PEER_REGISTRATION)
    message(STATUS "ndtloc_bench: PCL peer benchmarks enabled (${PCL_PEER_INCLUDE})")
    target_sources(ndtloc_bench PRIVATE peers/pcl_pcd.cpp peers/pcl_ndt.cpp peers/pcl_localization.cpp)
    target_compile_definitions(ndtloc_bench PRIVATE NDTLOC_PEERS)
    target_include_directories(ndtloc_bench SYSTEM PRIVATE ${PCL_PEER_INCLUDE})
    target_link_libraries(ndtloc_bench PRIVATE ${PCL_PEER_REGISTRATION} ${PCL_PEER_FILTERS} ${PCL_PEER_SEARCH}
                                               ${PCL_PEER_KDTREE} ${PCL_PEER_IO} ${PCL_PEER_COMMON})
  else()
    message(WARNING "NDTLOC_PEERS=ON but PCL was not found: peer benchmarks skipped (scripts/install-deps.sh --peers)")
  endif()
endif()

# The suite must keep running: a short smoke run in the test suite (timings are not judged there).
if(NDTLOC_BUILD_TESTS)
  add_test(NAME bench_smoke COMMAND ndtloc_bench --benchmark_filter=pcd_load/binary_compressed/1M/ndtloc
                                    --benchmark_min_time=0.01)
  set_tests_properties(bench_smoke PROPERTIES LABELS "bench" TIMEOUT 300)
endif()
