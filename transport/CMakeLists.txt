# transport: ROS-2-compatible messages over Fast DDS. Depends on core.
#
# The message code is generated at build time by fastddsgen from idl/<pkg>/msg/<Name>.idl (never
# checked in), all in one run into a scratch directory, from which each type's four files are
# copied to gen/<pkg>/msg/, which is what the generated #includes expect.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen)
if(NOT FASTDDSGEN)
  message(FATAL_ERROR "fastddsgen not found: it generates the DDS message code (Debian: apt install fastddsgen, "
                      "or run scripts/install-deps.sh)")
endif()

set(NDTLOC_MESSAGES
  builtin_interfaces/msg/Time
  std_msgs/msg/Header std_msgs/msg/String
  geometry_msgs/msg/Point geometry_msgs/msg/Vector3 geometry_msgs/msg/Quaternion geometry_msgs/msg/Pose
  geometry_msgs/msg/PoseWithCovariance geometry_msgs/msg/PoseWithCovarianceStamped geometry_msgs/msg/Twist
  geometry_msgs/msg/TwistWithCovariance geometry_msgs/msg/TwistWithCovarianceStamped geometry_msgs/msg/Transform
  geometry_msgs/msg/TransformStamped geometry_msgs/msg/Accel geometry_msgs/msg/AccelWithCovariance
  geometry_msgs/msg/AccelWithCovarianceStamped
  sensor_msgs/msg/PointField sensor_msgs/msg/PointCloud2 sensor_msgs/msg/Imu sensor_msgs/msg/NavSatStatus
  sensor_msgs/msg/NavSatFix sensor_msgs/msg/LaserScan
  tf2_msgs/msg/TFMessage
  nav_msgs/msg/Odometry
  rmw_dds_common/msg/Gid rmw_dds_common/msg/NodeEntitiesInfo rmw_dds_common/msg/ParticipantEntitiesInfo
  diagnostic_msgs/msg/KeyValue diagnostic_msgs/msg/DiagnosticStatus diagnostic_msgs/msg/DiagnosticArray
  rosgraph_msgs/msg/Clock
  autoware_map_msgs/msg/AreaInfo autoware_map_msgs/msg/PointCloudMapCellMetaData
  autoware_map_msgs/msg/PointCloudMapCellWithID
  autoware_map_msgs/srv/GetPartialPointCloudMap_Request autoware_map_msgs/srv/GetPartialPointCloudMap_Response
  autoware_map_msgs/srv/GetDifferentialPointCloudMap_Request autoware_map_msgs/srv/GetDifferentialPointCloudMap_Response
)
# Parts of other messages that no topic carries on its own: generated, but not in the topic list.
# (Autoware's map services' requests and responses are topic types: rq/ and rr/ topics carry them.)
set(NDTLOC_PART_MESSAGES rmw_dds_common/msg/Gid rmw_dds_common/msg/NodeEntitiesInfo
  autoware_map_msgs/msg/AreaInfo autoware_map_msgs/msg/PointCloudMapCellMetaData
  autoware_map_msgs/msg/PointCloudMapCellWithID)
set(idl_dir ${CMAKE_CURRENT_SOURCE_DIR}/idl)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)

# The one list, as C++: every generated header, and NDTLOC_TOPIC_MESSAGES(X) = X(C++ type,
# "pkg/msg/Name") for each message a topic may carry (messages.hpp includes it).
set(message_includes "")
set(topic_messages "")
foreach(msg IN LISTS NDTLOC_MESSAGES)
  string(APPEND message_includes "#include \"${msg}.h\"\n")
  if(NOT msg IN_LIST NDTLOC_PART_MESSAGES)
    string(REPLACE "/" "::" cxx_type ${msg})
    string(APPEND topic_messages "  X(${cxx_type}, \"${msg}\") \\\n")
  endif()
endforeach()
file(CONFIGURE OUTPUT ${gen_dir}/ndtloc_message_list.hpp @ONLY CONTENT
     "// Generated from NDTLOC_MESSAGES in transport/CMakeLists.txt: do not edit.\n#pragma once\n\n@message_includes@\n#define NDTLOC_TOPIC_MESSAGES(X) \\\n@topic_messages@\n")
file(GLOB_RECURSE all_idl CONFIGURE_DEPENDS ${idl_dir}/*.idl)
# Their RIHS01 type hashes, NDTLOC_TYPE_HASHES(X) = X("pkg/msg/Name", "RIHS01_...") (names.cpp).
include(${CMAKE_CURRENT_SOURCE_DIR}/type_hashes.cmake)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${all_idl})
ndtloc_type_hashes(${idl_dir} "${NDTLOC_MESSAGES}" type_hashes)
file(CONFIGURE OUTPUT ${gen_dir}/ndtloc_type_hashes.hpp @ONLY CONTENT
     "// Generated from idl/ by type_hashes.cmake: do not edit.\n#pragma once\n\n#define NDTLOC_TYPE_HASHES(X) \\\n@type_hashes@\n")
# One fastddsgen run for every message: a JVM started once (25 s here for all 39, against 4.6 s
# for each of 39 runs). It writes each type flat into one scratch directory; each type's own four
# files are then copied to gen/<pkg>/msg/.
set(generated_sources)
set(generated_files)
set(idl_inputs)
set(copy_commands)
set(scratch ${CMAKE_CURRENT_BINARY_DIR}/gen_scratch)
list(LENGTH NDTLOC_MESSAGES message_count)
foreach(msg IN LISTS NDTLOC_MESSAGES)
  get_filename_component(name ${msg} NAME)
  get_filename_component(pkg_dir ${msg} DIRECTORY)
  set(out ${gen_dir}/${pkg_dir})
  list(APPEND idl_inputs ${idl_dir}/${msg}.idl)
  list(APPEND generated_files ${out}/${name}.h ${out}/${name}.cxx ${out}/${name}PubSubTypes.h ${out}/${name}PubSubTypes.cxx)
  list(APPEND copy_commands
       COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
       COMMAND ${CMAKE_COMMAND} -E copy ${scratch}/${name}.h ${scratch}/${name}.cxx ${scratch}/${name}PubSubTypes.h
               ${scratch}/${name}PubSubTypes.cxx ${out})
  list(APPEND generated_sources ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)
endforeach()
add_custom_command(
  OUTPUT ${generated_files}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${scratch}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${scratch}
  # -typeros2: the dds_ type names ROS 2 matches on; -cs: identifiers like String are not keywords.
  COMMAND ${FASTDDSGEN} -replace -cs -typeros2 -I ${idl_dir} -d ${scratch} ${idl_inputs}
  ${copy_commands}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  DEPENDS ${all_idl}
  COMMENT "fastddsgen: ${message_count} messages of idl/"
  VERBATIM)

# The generated code, compiled once; its warnings are not ours.
add_library(ndtloc_msgs STATIC ${generated_sources})
target_include_directories(ndtloc_msgs SYSTEM PUBLIC ${gen_dir})
target_compile_options(ndtloc_msgs PRIVATE -w)
target_link_libraries(ndtloc_msgs PUBLIC fastcdr fastrtps)

add_library(ndtloc_transport
  src/names.cpp
  src/ros_graph.cpp
  src/participant.cpp
  src/participant_options.cpp
  src/dds_domain.cpp
  src/dds_qos.cpp
  src/dds_security.cpp
  src/laser_scan.cpp
  src/point_cloud2.cpp
  src/geometry.cpp
  src/static_transforms.cpp
  src/cloud_subscriber.cpp
  src/transform_listener.cpp
)
add_library(ndtloc::transport ALIAS ndtloc_transport)
target_include_directories(ndtloc_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_transport PUBLIC ndtloc::core ndtloc_msgs)
