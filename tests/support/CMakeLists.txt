# Generated data and the location of ../shared/data, for the tests and the benchmarks.
add_library(ndtloc_testsupport STATIC md5.cpp test_support.cpp)
target_include_directories(ndtloc_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ndtloc_testsupport PUBLIC ndtloc::core)  # core only: the generators are pure computation
target_compile_definitions(ndtloc_testsupport PRIVATE NDTLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Generated data must be the same on every machine: no contraction into FMA.
target_compile_options(ndtloc_testsupport PRIVATE -ffp-contract=off)

add_executable(ndtloc_make_demo_map make_demo_map.cpp)
target_link_libraries(ndtloc_make_demo_map PRIVATE ndtloc_testsupport ndtloc::io)
