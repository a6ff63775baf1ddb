find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(transport/cyclone_peer)

add_executable(ndtloc_tests
  core/test_localization_monitors.cpp
  core/test_ndt.cpp
  core/test_ndt_map.cpp
  core/test_ndt_2d.cpp
  core/test_voxel_grid.cpp
  core/test_point_cloud.cpp
  core/test_trajectory.cpp
  core/test_running_statistics.cpp
  core/test_transform_buffer.cpp
  core/test_localizer.cpp
  core/test_match_quality.cpp
  core/test_match_covariance.cpp
  core/test_data_scale.cpp
  core/test_global_search.cpp
  core/test_global_search_real.cpp
  core/test_fusion.cpp
  drivers/test_ouster.cpp
  drivers/test_udp.cpp
  drivers/test_velodyne.cpp
  drivers/test_ouster_encoder.cpp
  drivers/test_velodyne_encoder.cpp
  io/test_pcd_generated.cpp
  io/test_pcd_real.cpp
  io/test_pcap.cpp
  io/test_bags_real.cpp
  io/test_mcap.cpp
  io/test_bags_generated.cpp
  io/test_bags_sqlite.cpp
  io/test_urdf.cpp
  io/test_pcd_fuzz.cpp
  io/test_demo_map.cpp
  io/test_map_tiles.cpp
  io/test_sample_csv.cpp
  io/test_occupancy_map.cpp
  runtime/test_run_config.cpp
  runtime/test_matcher_session.cpp
  runtime/test_daemon.cpp
  runtime/test_sensor_scan.cpp
  runtime/test_say_sparingly.cpp
  runtime/test_fusion_real.cpp
  runtime/test_gnss.cpp
  runtime/test_map_service.cpp
  sim/test_sim.cpp
  tools/test_cli.cpp
  tools/test_recorded_cli.cpp
  transport/test_messages.cpp
  transport/test_dds.cpp
  transport/test_interop.cpp
  transport/test_localization_monitor_node.cpp
  transport/test_topic_cli.cpp
  transport/test_bag_dds.cpp
  transport/test_fusion_dds.cpp
  transport/test_security.cpp
  transport/test_services.cpp
  transport/test_ros_graph.cpp
  viewer/test_viewer.cpp
)
find_package(Boost 1.74 REQUIRED)  # the viewer's tests speak WebSocket and HTTP with Beast
target_link_libraries(ndtloc_tests PRIVATE ndtloc::viewer Boost::headers yaml-cpp PkgConfig::SQLITE3 BZip2::BZip2 PkgConfig::LZ4 nlohmann_json::nlohmann_json ndtloc::runtime ndtloc::sim ndtloc::transport ndtloc::drivers ndtloc::io ndtloc::core ndtloc_testsupport GTest::gtest_main)
target_compile_definitions(ndtloc_tests PRIVATE NDTLOC_CLI="$<TARGET_FILE:ndtloc>" NDTLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                          NDTLOC_CYCLONE_PEER="$<TARGET_FILE:ndtloc_cyclone_peer>")
add_dependencies(ndtloc_tests ndtloc ndtloc_cyclone_peer ekf_node ukf_node navsat_transform_node localization_monitor)
gtest_discover_tests(ndtloc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# transport/type_hashes.cmake (the RIHS01 hashes of idl/) on a service of ROS 2 Jazzy's own.
add_test(NAME TypeHashes.AServiceHashesAsRos2JazzysDoes
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/type_hashes_test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/transport/type_hashes_test.cmake)

# End to end through the daemon: a simulated drive and full replays (about a minute); labelled slow,
# which the sanitizer run leaves out.
add_executable(ndtloc_e2e_tests runtime/test_daemon_e2e.cpp)
target_link_libraries(ndtloc_e2e_tests PRIVATE nlohmann_json::nlohmann_json ndtloc::transport ndtloc::io ndtloc::core ndtloc_testsupport
                                               GTest::gtest_main)
# They share one simulated drive, generated once per ctest run by the e2e_drive fixture (a test binary
# run on its own generates it when missing).
set(NDTLOC_E2E_DATA "${CMAKE_CURRENT_BINARY_DIR}/e2e_drive")
set(NDTLOC_E2E_SIMULATE ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:ndtloc> -DDEMO=${PROJECT_SOURCE_DIR}/maps/demo
    -DOUT=${NDTLOC_E2E_DATA} -P ${CMAKE_CURRENT_SOURCE_DIR}/runtime/simulate_e2e_drive.cmake)
target_compile_definitions(ndtloc_e2e_tests PRIVATE NDTLOC_CLI="$<TARGET_FILE:ndtloc>" NDTLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                          NDTLOC_CYCLONE_PEER="$<TARGET_FILE:ndtloc_cyclone_peer>" NDTLOC_E2E_DATA="${NDTLOC_E2E_DATA}"
                          NDTLOC_CMAKE="${CMAKE_COMMAND}"
                          NDTLOC_E2E_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/runtime/simulate_e2e_drive.cmake")
target_include_directories(ndtloc_e2e_tests PRIVATE transport)
add_dependencies(ndtloc_e2e_tests ndtloc lidar_driver pointcloud_map_loader voxel_filter ndt_scanmatcher ndtloc_cyclone_peer)
add_test(NAME e2e_simulated_drive COMMAND ${NDTLOC_E2E_SIMULATE})
set_tests_properties(e2e_simulated_drive PROPERTIES FIXTURES_SETUP e2e_drive TIMEOUT 900 LABELS slow)
gtest_discover_tests(ndtloc_e2e_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS slow FIXTURES_REQUIRED e2e_drive)
# Real sequences recorded by others (../shared/data/sequences; skipped when absent), and the
# simulator's keyframe sequences, localized with the defaults: a few minutes, labelled slow.
add_executable(ndtloc_real_tests runtime/test_real_sequences.cpp)
target_link_libraries(ndtloc_real_tests PRIVATE nlohmann_json::nlohmann_json ndtloc::io ndtloc::core ndtloc_testsupport GTest::gtest_main)
target_compile_definitions(ndtloc_real_tests PRIVATE NDTLOC_CLI="$<TARGET_FILE:ndtloc>" NDTLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(ndtloc_real_tests ndtloc)
gtest_discover_tests(ndtloc_real_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS slow)
# A minute of scripts/soak.sh on the e2e drive: the daemon on the capture looped in real time
# (the 30-minute runs, and the node pipeline's, are the script's, reported in the closing notes).
# Alone (RUN_SERIAL), and its latencies reported, not judged: a tenth of a minute is ~60 scans, and
# this VM's speed drifts within a run by more than the p99 verdict allows (CI failed on 5.8 -> 8.8 ms
# with nothing else running); the 30-minute runs judge it.
add_test(NAME soak_daemon_one_minute
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/soak.sh 1 --bin ${CMAKE_BINARY_DIR}/bin --data ${NDTLOC_E2E_DATA}
                 --out ${CMAKE_BINARY_DIR}/soak/daemon --latency-unjudged)
set_tests_properties(soak_daemon_one_minute PROPERTIES FIXTURES_REQUIRED e2e_drive LABELS slow TIMEOUT 300 RUN_SERIAL TRUE
                     ENVIRONMENT "ROS_DOMAIN_ID=11")

# Steady state, counted: allocations a scan and the heap in use over hundreds of scans. Its own
# executable, since it replaces the global operator new.
add_executable(ndtloc_steady_tests steady/test_steady_state.cpp)
target_link_libraries(ndtloc_steady_tests PRIVATE ndtloc::runtime ndtloc::transport ndtloc::core ndtloc_testsupport GTest::gtest_main)
gtest_discover_tests(ndtloc_steady_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# What `cmake --install` puts where the systemd unit expects it.
add_test(NAME install_layout COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${CMAKE_BINARY_DIR})

# The NDT score kernel's AVX copies export nothing an ordinary caller could bind to.
add_test(NAME kernel_symbols COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
         "-DOBJECTS=$<JOIN:$<TARGET_OBJECTS:ndtloc_core>,|>" -P ${CMAKE_CURRENT_SOURCE_DIR}/core/check_kernel_symbols.cmake)
