# CTest firmware_m7_policy_qemu (cmake -P): runs each policy image (firmware/m7/policy_main.cpp:
# one generated policy alone) in QEMU mps2-an500 and requires exit 0 with every golden value
# bit-identical (the reference evaluator's bits from the host) and the icount calibration exact;
# prints the instructions per controller_step (ticks x 40, as firmware_m7_qemu). In each image: no
# libm symbol (fmaf, sqrtf, ...); an fma image must contain vfma.f32 (the instruction, not a
# call), a strict one must not.
# Images named evade_fw_m4_* run on mps2-an386 (Cortex-M4F), the others on mps2-an500 (M7).
#   -DQEMU=... -DNM=... -DOBJDUMP=... -DIMAGES=a.elf,b.elf
foreach(var QEMU NM OBJDUMP IMAGES)
  if(NOT ${var})
    message(FATAL_ERROR "firmware_m7_policy_qemu: ${var} not set")
  endif()
endforeach()

set(failed "")
string(REPLACE "," ";" images "${IMAGES}")
foreach(image ${images})
  get_filename_component(label ${image} NAME_WE)
  set(machine mps2-an500)
  if(label MATCHES "^evade_fw_m4_")
    set(machine mps2-an386)
  endif()
  execute_process(
    COMMAND ${QEMU} -M ${machine} -display none -monitor none -serial none -icount shift=0
            -semihosting-config enable=on,target=native -kernel ${image}
    OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 120)
  string(APPEND out "${err}")  # QEMU writes semihosting output to stderr
  message("${label} (QEMU ${machine}):\n${out}")
  if(NOT rc EQUAL 0)
    string(APPEND failed "${label}: exit status ${rc}; ")
  endif()
  if(NOT out MATCHES "policy: arithmetic (strict|fma) golden compared [1-9][0-9]* mismatches 0\n")
    string(APPEND failed "${label}: golden values differ or missing; ")
  endif()
  set(arithmetic "${CMAKE_MATCH_1}")
  if(NOT out MATCHES "calibration: 2000000 instructions 50000 ticks")
    string(APPEND failed "${label}: icount calibration is not 40 instructions per tick; ")
  endif()
  if(out MATCHES "max_ticks ([0-9]+) mean_ticks ([0-9]+)")
    math(EXPR max_insn "${CMAKE_MATCH_1} * 40")
    math(EXPR mean_insn "${CMAKE_MATCH_2} * 40")
    message("${label}: controller_step max ${max_insn} instructions, mean ${mean_insn} (+-40)")
  endif()
  execute_process(COMMAND ${NM} ${image} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR symbols MATCHES "[ \n](fmaf?|sqrtf?|sinf?|cosf?|expf?|tanhf?)\n")
    string(APPEND failed "${label}: calls libm (${CMAKE_MATCH_1}) or nm failed; ")
  endif()
  execute_process(COMMAND ${OBJDUMP} -d ${image} OUTPUT_VARIABLE code RESULT_VARIABLE rc)
  if(code MATCHES "\tvfma\\.f32\t")
    set(has_vfma 1)
  else()
    set(has_vfma 0)
  endif()
  if(arithmetic STREQUAL "fma" AND NOT has_vfma)
    string(APPEND failed "${label}: an fma policy without vfma.f32; ")
  elseif(arithmetic STREQUAL "strict" AND has_vfma)
    string(APPEND failed "${label}: a strict policy with vfma.f32 (contraction); ")
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "firmware_m7_policy_qemu: ${failed}")
endif()
message("firmware_m7_policy_qemu: every image's golden bits identical to the host reference")
