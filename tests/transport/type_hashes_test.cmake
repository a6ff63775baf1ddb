# transport/type_hashes.cmake against hashes the ROS 2 Jazzy packages were generated with, for a
# service (std_srvs/srv/SetBool: its request, response, event and the service type) and for
# service_msgs/msg/ServiceEventInfo, from IDL written here as rosidl_adapter writes it.
#   cmake -DSOURCE=repository -DWORK=scratch directory -P type_hashes_test.cmake
cmake_minimum_required(VERSION 3.22)
include(${SOURCE}/transport/type_hashes.cmake)
set(idl ${WORK}/idl)
file(REMOVE_RECURSE ${idl})
file(MAKE_DIRECTORY ${idl}/std_srvs/srv)
file(COPY ${SOURCE}/transport/idl/builtin_interfaces ${SOURCE}/transport/idl/service_msgs DESTINATION ${idl})
file(WRITE ${idl}/std_srvs/srv/SetBool_Request.idl
     "module std_srvs { module srv {\nstruct SetBool_Request {\n  boolean data;\n};\n}; };\n")
file(WRITE ${idl}/std_srvs/srv/SetBool_Response.idl
     "module std_srvs { module srv {\nstruct SetBool_Response {\n  boolean success;\n  string message;\n};\n}; };\n")
ndtloc_type_hashes(${idl} "builtin_interfaces/msg/Time;service_msgs/msg/ServiceEventInfo;std_srvs/srv/SetBool_Request;std_srvs/srv/SetBool_Response" table)
set(jazzy
  "service_msgs/msg/ServiceEventInfo=RIHS01_41bcbbe07a75c9b52bc96bfd5c24d7f0fc0a08c0cb7921b3373c5732345a6f45"
  "std_srvs/srv/SetBool_Request=RIHS01_c62fbb99d94e1b25e8ef9e109f9581956bb1b3361a45a4e5810c36a90d29932e"
  "std_srvs/srv/SetBool_Response=RIHS01_d0814e7f7b4880ab77e9c57426c7aa1562ab69f11eef8e2e968812f9cbd0b059"
  "std_srvs/srv/SetBool_Event=RIHS01_3c4c20015afb4303eafd347b1d6a786f171a89c814726961a9593ef10df878cf"
  "std_srvs/srv/SetBool=RIHS01_abe9e4bb6b41b40e6789712c00ec8871923e089af3f667a79992a428cff2da0a")
set(failed 0)
foreach(entry IN LISTS jazzy)
  string(REPLACE "=" ";" pair "${entry}")
  list(GET pair 0 type)
  list(GET pair 1 hash)
  string(FIND "${table}" "X(\"${type}\", \"${hash}\")" at)
  if(at EQUAL -1)
    message(SEND_ERROR "${type}: not ${hash}")
    set(failed 1)
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "type hashes differ from ROS 2 Jazzy's; computed:\n${table}")
endif()
message(STATUS "5 type hashes equal to ROS 2 Jazzy's")
