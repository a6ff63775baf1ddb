# An independent DDS peer for the interoperability tests, written against Cyclone DDS in C with its
# own idlc-generated types. Built only with the tests.
enable_language(C)
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET ndtloc_cyclone_types FILES ros_types.idl DEFAULT_EXTENSIBILITY final)
add_executable(ndtloc_cyclone_peer peer.c)
target_link_libraries(ndtloc_cyclone_peer PRIVATE ndtloc_cyclone_types CycloneDDS::ddsc)
set_target_properties(ndtloc_cyclone_peer PROPERTIES C_STANDARD 11)
