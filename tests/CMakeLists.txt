find_package(GTest REQUIRED)
include(GoogleTest)

# Generated data and the location of ../shared/data, for the tests and the benchmarks.
add_library(ndtloc_testsupport STATIC support/test_support.cpp)
target_include_directories(ndtloc_testsupport PUBLIC support)
target_link_libraries(ndtloc_testsupport PUBLIC ndtloc::core)
target_compile_definitions(ndtloc_testsupport PRIVATE NDTLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(ndtloc_tests
  core/test_point_cloud.cpp
  io/test_pcd_generated.cpp
  io/test_pcd_real.cpp
  io/test_pcd_fuzz.cpp
  tools/test_cli.cpp
)
target_link_libraries(ndtloc_tests PRIVATE ndtloc::io ndtloc::core ndtloc_testsupport GTest::gtest_main)
target_compile_definitions(ndtloc_tests PRIVATE NDTLOC_CLI="$<TARGET_FILE:ndtloc>")
add_dependencies(ndtloc_tests ndtloc)
gtest_discover_tests(ndtloc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
