# The pipeline as separate processes, each a DDS participant under its ROS node name with its
# parameters in a ROS 2 parameter file: lidar_driver -> voxel_filter -> ndt_scanmatcher, and
# pointcloud_map_loader for /map, and localization_monitor beside any localizer. (`ndtloc run` is all
# of it in one process.)
foreach(node lidar_driver pointcloud_map_loader voxel_filter ndt_scanmatcher localization_monitor)
  add_executable(${node} ${node}.cpp)
  target_link_libraries(${node} PRIVATE ndtloc::runtime)
endforeach()

# robot_localization's filter nodes: one source, the filter chosen by the executable.
add_executable(ekf_node filter_node.cpp)
target_link_libraries(ekf_node PRIVATE ndtloc::runtime)
add_executable(ukf_node filter_node.cpp)
target_link_libraries(ukf_node PRIVATE ndtloc::runtime)
target_compile_definitions(ukf_node PRIVATE NDTLOC_FILTER_UKF=1)
add_executable(navsat_transform_node navsat_transform_node.cpp)
target_link_libraries(navsat_transform_node PRIVATE ndtloc::runtime)
