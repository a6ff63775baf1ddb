# The pipeline as separate processes, each a DDS participant under its ROS node name with its
# parameters in a ROS 2 parameter file: lidar_driver -> voxel_filter -> ndt_scanmatcher, and
# pointcloud_map_loader for /map. (`ndtloc run` is all of it in one process.)
foreach(node lidar_driver pointcloud_map_loader voxel_filter ndt_scanmatcher)
  add_executable(${node} ${node}.cpp)
  target_link_libraries(${node} PRIVATE ndtloc::runtime)
endforeach()
