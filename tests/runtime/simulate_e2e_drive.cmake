# The end-to-end tests' data, generated once per test run and shared by all of them (ctest fixture
# e2e_drive): the demo town's map at 0.2 m and a 60 s VLP-32C drive along its route.
#   cmake -DCLI=path/to/ndtloc -DDEMO=maps/demo -DOUT=dir -P simulate_e2e_drive.cmake
# OUT/complete marks a finished generation; a partial one is removed first.
foreach(v CLI DEMO OUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "simulate_e2e_drive.cmake: -D${v}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
execute_process(COMMAND "${CLI}" sim map --world "${DEMO}/world.yaml" --spacing 0.2 --out "${OUT}/map.pcd"
                COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND "${CLI}" sim drive --world "${DEMO}/world.yaml" --route "${DEMO}/route.yaml"
                        --sensor vlp32c --duration 60 --out "${OUT}/drive"
                COMMAND_ERROR_IS_FATAL ANY)
file(TOUCH "${OUT}/complete")
