# The instruction-set copies of the NDT score kernel must define nothing but their entry point: a weak
# (inline, COMDAT) symbol defined there could be the copy the linker keeps for baseline callers, and
# run AVX-512 code on a CPU without it. Run as: cmake -DNM=nm -DOBJECTS="a.o|b.o|..." -P this file.
string(REPLACE "|" ";" objects "${OBJECTS}")
set(checked 0)
foreach(object IN LISTS objects)
  if(NOT object MATCHES "ndt_score_kernel_(avx2|avx512)\\.cpp\\.o$")
    continue()
  endif()
  execute_process(COMMAND ${NM} -C --defined-only ${object} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${object}")
  endif()
  string(REPLACE "\n" ";" lines "${symbols}")
  foreach(line IN LISTS lines)
    # Global definitions: T/D/B/R (strong) or W/V/u (weak, unique). Local ones (lower case) are private.
    # DW.ref.__gxx_personality_v0 (with exception tables, e.g. the sanitizer build) is a pointer to
    # the C++ runtime's personality routine: data, no code of ours.
    if(line MATCHES "^[0-9a-f]+ ([TDBRWVu]) (.*)$")
      set(kind "${CMAKE_MATCH_1}")
      set(name "${CMAKE_MATCH_2}")
      if(NOT name MATCHES "^ndtloc::detail::kernel_(avx2|avx512)::accumulate\\(" AND
         NOT name STREQUAL "DW.ref.__gxx_personality_v0")
        message(FATAL_ERROR "${object} exports ${kind} ${name}")
      endif()
    endif()
  endforeach()
  math(EXPR checked "${checked} + 1")
endforeach()
if(checked EQUAL 0)
  message(STATUS "no instruction-set kernels in this build (not x86-64, or NDTLOC_NATIVE)")
else()
  message(STATUS "${checked} kernel objects export only their entry point")
endif()
