# CTest firmware_m7_qemu (cmake -P): runs the Cortex-M7 check image in QEMU mps2-an500 and the same
# checks on the host (evade-firmware-replay), and requires identical golden and replay lines
# (output hashes; also with the safety filter, projection and planning mode) and a passing exit status from both. Under -icount shift=0 QEMU advances its
# clock 1 ns per instruction, so the image's calibration loop (2,000,000 instructions) must read
# 50,000 SysTick ticks (25 MHz): then ticks x 40 = instructions, and the timing line gives the
# instruction count of the control cycle.
#   -DQEMU=... -DELF=... -DHOST_REPLAY=... [-DMACHINE=mps2-an386 -DLABEL="Cortex-M4F" -DNAME=...]
# (firmware_m4_int8_qemu: the Cortex-M4F check image with the int8 policy, against
# evade-firmware-replay-int8).
foreach(var QEMU ELF HOST_REPLAY)
  if(NOT ${var})
    message(FATAL_ERROR "firmware_m7_qemu: ${var} not set")
  endif()
endforeach()
if(NOT MACHINE)
  set(MACHINE mps2-an500)
endif()
if(NOT LABEL)
  set(LABEL "Cortex-M7")
endif()
if(NOT NAME)
  set(NAME firmware_m7_qemu)
endif()

execute_process(COMMAND ${HOST_REPLAY} OUTPUT_VARIABLE host RESULT_VARIABLE host_rc TIMEOUT 120)
execute_process(
  COMMAND ${QEMU} -M ${MACHINE} -display none -monitor none -serial none -icount shift=0
          -semihosting-config enable=on,target=native -kernel ${ELF}
  OUTPUT_VARIABLE target ERROR_VARIABLE target_err RESULT_VARIABLE target_rc TIMEOUT 300)
string(APPEND target "${target_err}")  # QEMU writes semihosting output to stderr
message("host (evade-firmware-replay):\n${host}")
message("target (QEMU ${MACHINE}, ${LABEL}):\n${target}")

function(line_of text prefix out)
  string(REGEX MATCH "${prefix}[^\n]*" m "${text}")
  set(${out} "${m}" PARENT_SCOPE)
endfunction()

set(failed "")
if(NOT host_rc EQUAL 0)
  string(APPEND failed "host replay exit status ${host_rc}; ")
endif()
if(NOT target_rc EQUAL 0)
  string(APPEND failed "target exit status ${target_rc}; ")
endif()
foreach(prefix "golden: " "replay: " "filter: " "planning: ")
  line_of("${host}" "${prefix}" h)
  line_of("${target}" "${prefix}" t)
  if(h STREQUAL "" OR NOT h STREQUAL t)
    string(APPEND failed "'${prefix}' lines differ (host '${h}', target '${t}'); ")
  endif()
endforeach()
line_of("${target}" "calibration: " cal)
if(NOT cal STREQUAL "calibration: 2000000 instructions 50000 ticks")
  string(APPEND failed "icount calibration is '${cal}', not 40 instructions per tick; ")
endif()
line_of("${target}" "timing: " timing)
if(timing MATCHES "max_ticks ([0-9]+) mean_ticks ([0-9]+)")
  math(EXPR max_insn "${CMAKE_MATCH_1} * 40")
  math(EXPR mean_insn "${CMAKE_MATCH_2} * 40")
  message("control cycle on target: max ${max_insn} instructions, mean ${mean_insn} (+-40)")
endif()
line_of("${target}" "filter_timing: " ftiming)
if(ftiming MATCHES "cycle max_ticks ([0-9]+) mean_ticks ([0-9]+) filter max_ticks ([0-9]+) mean_ticks ([0-9]+)")
  math(EXPR cmax "${CMAKE_MATCH_1} * 40")
  math(EXPR cmean "${CMAKE_MATCH_2} * 40")
  math(EXPR fmax "${CMAKE_MATCH_3} * 40")
  math(EXPR fmean "${CMAKE_MATCH_4} * 40")
  message("control cycle with the safety filter on target: max ${cmax} instructions, mean ${cmean}; "
          "the filter alone: max ${fmax}, mean ${fmean} (+-40)")
endif()
line_of("${target}" "planning_timing: " ptiming)
if(ptiming MATCHES "cycle max_ticks ([0-9]+) mean_ticks ([0-9]+) filter max_ticks ([0-9]+) mean_ticks ([0-9]+)")
  math(EXPR cmax "${CMAKE_MATCH_1} * 40")
  math(EXPR cmean "${CMAKE_MATCH_2} * 40")
  math(EXPR fmax "${CMAKE_MATCH_3} * 40")
  math(EXPR fmean "${CMAKE_MATCH_4} * 40")
  message("control cycle with the planning filter on target: max ${cmax} instructions, mean ${cmean}; "
          "the filter alone: max ${fmax}, mean ${fmean} (+-40)")
endif()
line_of("${host}" "filter: " hfilter)
if(NOT hfilter MATCHES " acted [1-9]")
  string(APPEND failed "the safety filter never acted in the recorded episode ('${hfilter}'); ")
endif()
if(failed)
  message(FATAL_ERROR "${NAME}: ${failed}")
endif()
message("${NAME}: host and target bits identical")
