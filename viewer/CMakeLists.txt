# viewer: the browser viewer's server (HTTP and foxglove.websocket.v1 on one port) and its page, fed
# from DDS topics. Depends on transport (CDR), io (ros2msg definitions) and core; used by runtime
# (the daemon's viewer) and tools (`ndtloc view`).
find_package(Boost 1.74 REQUIRED)  # header-only: Beast and Asio (Debian libboost-dev)
find_package(Threads REQUIRED)

# The page's files, embedded in the library at build time.
file(GLOB web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
set(web_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_files.cpp)
add_custom_command(
  OUTPUT ${web_cpp}
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/web -DOUT=${web_cpp} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "viewer: embedding web/"
  VERBATIM)

add_library(ndtloc_viewer
  src/foxglove.cpp
  src/send_queue.cpp
  src/viewer_server.cpp
  src/dds_bridge.cpp
  ${web_cpp}
)
add_library(ndtloc::viewer ALIAS ndtloc_viewer)
target_include_directories(ndtloc_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ndtloc_viewer PUBLIC ndtloc::transport ndtloc::io ndtloc::core
                                    PRIVATE Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
# No Beast or Asio configuration macros here: every file that includes Beast (the tests' clients
# too) must see the same inline definitions.
