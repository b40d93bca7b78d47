# CTest driver (cmake -P): installs the evade build into a prefix inside the build tree, then
# configures, builds and runs tests/consumer against it.
#   -DEVADE_BUILD_DIR=<evade build> -DEVADE_SOURCE_DIR=<evade source> -DWORK_DIR=<scratch dir>
#   -DMODEL=<model file>
foreach(var EVADE_BUILD_DIR EVADE_SOURCE_DIR WORK_DIR MODEL)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer_test.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "[${step}] ${out}${err}")
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "consumer test: ${step} failed (status ${status})")
  endif()
endfunction()

set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${prefix}" "${build}")
run(install "${CMAKE_COMMAND}" --install "${EVADE_BUILD_DIR}" --prefix "${prefix}")
foreach(installed bin/evade-codegen include/evade/runtime/policy_eval.hpp
                  lib/cmake/evade/evadeConfig.cmake lib/cmake/evade/EvadePolicy.cmake)
  if(NOT EXISTS "${prefix}/${installed}")
    message(FATAL_ERROR "consumer test: ${installed} was not installed")
  endif()
endforeach()
# Only the prefix: the consumer must not see the evade source or build tree.
run(configure "${CMAKE_COMMAND}" -S "${EVADE_SOURCE_DIR}/tests/consumer" -B "${build}"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}" "-DMODEL=${MODEL}")
run(build "${CMAKE_COMMAND}" --build "${build}")
run(run "${build}/consumer")
