# io: files (PCD, pcap, recordings, trajectories, URDF, odometry and IMU CSVs). Depends on core only.
add_library(ndtloc_io
  src/bag_convert.cpp
  src/bag_open.cpp
  src/bag_twists.cpp
  src/bag_ros1.cpp
  src/bag_sqlite.cpp
  src/ros_messages.cpp
  src/ros2_definitions.cpp
  src/mcap_writer.cpp
  src/compression.cpp
  src/mcap_reader.cpp
  src/mapped_file.cpp
  src/map_tiles.cpp
  src/compiled_map.cpp
  src/map_compile.cpp
  src/occupancy_map.cpp
  src/odometry_csv.cpp
  src/pcap.cpp
  src/pcap_writer.cpp
  src/trajectory.cpp
  src/scan_folder.cpp
  src/pcd_header.cpp
  src/pcd_read.cpp
  src/pcd_write.cpp
  src/urdf.cpp
)
add_library(ndtloc::io ALIAS ndtloc_io)
target_include_directories(ndtloc_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_io PUBLIC ndtloc::core PRIVATE liblzf::liblzf TBB::tbb PkgConfig::PCAP tinyxml2::tinyxml2 yaml-cpp
                                          PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::SQLITE3 BZip2::BZip2)
