# CTest firmware_m7_app_qemu (cmake -P): the application image (app_main.cpp, board HAL, SysTick
# loop) built with scripted drivers runs in QEMU mps2-an500 for app_script::kCycles control
# cycles and prints the hash of every command it wrote; the host (evade-firmware-app-script)
# computes the same cycles from the same inputs. Both lines must be identical.
# sleep=off: the image waits for SysTick in wfi; QEMU then jumps to the next timer event.
#   -DQEMU=... -DELF=... -DHOST=...
foreach(var QEMU ELF HOST)
  if(NOT ${var})
    message(FATAL_ERROR "firmware_m7_app_qemu: ${var} not set")
  endif()
endforeach()

execute_process(COMMAND ${HOST} OUTPUT_VARIABLE host RESULT_VARIABLE host_rc TIMEOUT 60)
execute_process(
  COMMAND ${QEMU} -M mps2-an500 -display none -monitor none -serial none -icount shift=0,sleep=off
          -semihosting-config enable=on,target=native -kernel ${ELF}
  OUTPUT_VARIABLE target ERROR_VARIABLE target_err RESULT_VARIABLE target_rc TIMEOUT 300)
string(APPEND target "${target_err}")  # QEMU writes semihosting output to stderr
message("host (evade-firmware-app-script):\n${host}")
message("target (QEMU mps2-an500, application image):\n${target}")

string(REGEX MATCH "commands: cycles ([0-9]+) hash [0-9a-f]+" h "${host}")
set(host_cycles "${CMAKE_MATCH_1}")
string(REGEX MATCH "commands: cycles [0-9]+ hash [0-9a-f]+" t "${target}")
set(failed "")
if(NOT host_rc EQUAL 0)
  string(APPEND failed "host exit status ${host_rc}; ")
endif()
if(NOT target_rc EQUAL 0)
  string(APPEND failed "target exit status ${target_rc}; ")
endif()
if(h STREQUAL "" OR NOT h STREQUAL t)
  string(APPEND failed "'commands:' lines differ (host '${h}', target '${t}'); ")
endif()
if(host_cycles STREQUAL "" OR host_cycles LESS 100)
  string(APPEND failed "only '${host_cycles}' cycles; ")
endif()
if(failed)
  message(FATAL_ERROR "firmware_m7_app_qemu: ${failed}")
endif()
message("firmware_m7_app_qemu: ${host_cycles} cycles, host and target commands identical")
