# Harnesses for every parser of untrusted bytes, each linking the libraries it exercises.
# NDTLOC_FUZZ=ON (clang): libFuzzer's, everything built with -fsanitize=fuzzer-no-link,address,undefined
# by the top level; scripts/fuzz.sh builds them, writes the seeds (fuzz_seeds) and runs each.
# Otherwise (with the tests): the same harnesses under fuzz_driver.cpp (random mutations, no
# coverage), each a test that runs its seeds and mutations for NDTLOC_FUZZ_TEST_SECONDS - under
# the sanitizers in the ASan build of every CI run.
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
  if(NDTLOC_FUZZ)
    add_executable(${name} ${name}.cpp)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${name}.cpp fuzz_driver.cpp)
  endif()
  target_link_libraries(${name} PRIVATE ${library})
  list(APPEND NDTLOC_FUZZ_TARGETS ${name})
endforeach()
target_link_libraries(fuzz_config PRIVATE ndtloc::drivers ndtloc::io)
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE ndtloc::sim ndtloc::transport ndtloc::io ndtloc_testsupport)
target_compile_definitions(fuzz_seeds PRIVATE NDTLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_custom_target(fuzzers DEPENDS ${NDTLOC_FUZZ_TARGETS} fuzz_seeds)

if(NOT NDTLOC_FUZZ AND NDTLOC_BUILD_TESTS)
  set(NDTLOC_FUZZ_TEST_SECONDS 10 CACHE STRING "Seconds of random mutations per harness test")
  set(corpus ${CMAKE_BINARY_DIR}/fuzz-corpus)
  add_test(NAME fuzz_seeds COMMAND ${CMAKE_COMMAND} -E env bash -c "rm -rf '${corpus}' && '$<TARGET_FILE:fuzz_seeds>' '${corpus}'")
  set_tests_properties(fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_corpus LABELS fuzz)
  foreach(name IN LISTS NDTLOC_FUZZ_TARGETS)
    set(extra)
    if(name STREQUAL "fuzz_pcd")
      set(extra ${PROJECT_SOURCE_DIR}/maps/demo/scan.pcd)
    endif()
    add_test(NAME ${name} COMMAND ${name} --seconds ${NDTLOC_FUZZ_TEST_SECONDS} --crash-dir ${CMAKE_BINARY_DIR}
                                  ${corpus}/${name} ${extra})
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED fuzz_corpus LABELS fuzz TIMEOUT 300)
  endforeach()
endif()
