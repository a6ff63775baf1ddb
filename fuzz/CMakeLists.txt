# libFuzzer harnesses for every parser of untrusted bytes (NDTLOC_FUZZ=ON, clang): each links the
# libraries it exercises, all built with -fsanitize=fuzzer-no-link,address,undefined by the top
# level. scripts/fuzz.sh builds them, writes the seeds (fuzz_seeds) and runs each.
set(NDTLOC_FUZZERS
  fuzz_pcd=ndtloc::io
  fuzz_pcap=ndtloc::io
  fuzz_velodyne=ndtloc::drivers
  fuzz_ouster=ndtloc::sim
  fuzz_ros_messages=ndtloc::io
  fuzz_bag=ndtloc::io
  fuzz_config=ndtloc::runtime
  fuzz_cdr=ndtloc::transport
)
foreach(entry IN LISTS NDTLOC_FUZZERS)
  string(REPLACE "=" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 library)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${library})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND NDTLOC_FUZZ_TARGETS ${name})
endforeach()
target_link_libraries(fuzz_config PRIVATE ndtloc::drivers ndtloc::io)
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE ndtloc::sim ndtloc::transport ndtloc::io ndtloc_testsupport)
add_custom_target(fuzzers DEPENDS ${NDTLOC_FUZZ_TARGETS} fuzz_seeds)
