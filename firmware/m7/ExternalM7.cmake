# The Cortex-M7 images as an ExternalProject with their own toolchain, whenever the Arm
# bare-metal toolchain is installed (scripts/setup.sh installs it). No host flags are passed in
# (sanitizers, -march=native): the images always build the same way.
find_program(EVADE_ARM_GXX arm-none-eabi-g++)
find_program(EVADE_QEMU_ARM qemu-system-arm)
if(NOT EVADE_ARM_GXX)
  message(STATUS "firmware: arm-none-eabi-g++ not found: skipping the Cortex-M7 images "
                 "(scripts/setup.sh installs gcc-arm-none-eabi)")
  if(EVADE_BUILD_TESTS)  # the Cortex-M7 tests show up as SKIPPED, not as absent
    foreach(t firmware_m7_image firmware_m7_stack firmware_m7_heap_canary firmware_m7_qemu
              firmware_m7_app_qemu firmware_m7_policy_qemu firmware_m4_int8_image
              firmware_m4_int8_stack firmware_m4_int8_app_image firmware_m4_int8_app_stack
              firmware_m4_int8_qemu)
      evade_add_skipped_test(${t} "arm-none-eabi-g++ not found (apt-get install gcc-arm-none-eabi)")
    endforeach()
  endif()
  return()
endif()
include(ExternalProject)
set(EVADE_M7_BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/m7)

# Policy images (firmware/m7/policy_main.cpp): the shipped model alone in other code generator
# profiles, for their golden bits and instruction counts on the target (firmware_m7_policy_qemu).
# Only their sources are generated here; the host compiles none of them but the int8 one (below).
get_target_property(shipped_dir evade_shipped_policy EVADE_POLICY_DIR)
set(EVADE_M7_POLICY_VARIANTS "${shipped_dir}:evade_shipped_policy")  # DIR:NAME, the shipped strict/32
set(m7_policy_sources "")
foreach(variant "strict;16" "fma;16")
  list(GET variant 0 arithmetic)
  list(GET variant 1 width)
  set(name evade_m7_policy_${arithmetic}${width})
  evade_add_policy(TARGET ${name} MODEL ${PROJECT_SOURCE_DIR}/models/policy.safetensors
                   ARITHMETIC ${arithmetic} PANEL_WIDTH ${width})
  set_target_properties(${name} PROPERTIES EXCLUDE_FROM_ALL ON)
  get_target_property(dir ${name} EVADE_POLICY_DIR)
  list(APPEND EVADE_M7_POLICY_VARIANTS "${dir}:${name}")
  list(APPEND m7_policy_sources ${dir}/${name}.cpp ${dir}/${name}.hpp ${dir}/${name}_golden.hpp)
endforeach()
# The shipped model quantized (models/policy_int8.safetensors: int8 weights, per-output scales) in
# fma with panels of 12: the policy image a Cortex-M4F with 256 KiB of flash runs (its evade_fw_m4_
# image is checked against the M4F goals by firmware_m4_int8_image). 12 outputs leave registers for
# the scales and the dequantized weights: 806k instructions per controller_step against 967k with
# panels of 16, 830k with 8 (M4F, QEMU; docs/firmware.md).
set(name evade_m7_policy_int8_fma12)
evade_add_policy(TARGET ${name} MODEL ${PROJECT_SOURCE_DIR}/models/policy_int8.safetensors
                 ARITHMETIC fma PANEL_WIDTH 12)
set_target_properties(${name} PROPERTIES EXCLUDE_FROM_ALL ON)
get_target_property(dir ${name} EVADE_POLICY_DIR)
list(APPEND EVADE_M7_POLICY_VARIANTS "${dir}:${name}")
list(APPEND m7_policy_sources ${dir}/${name}.cpp ${dir}/${name}.hpp ${dir}/${name}_golden.hpp)
add_custom_target(evade_m7_policy_sources DEPENDS ${m7_policy_sources})
# The Cortex-M4F check image's host side: the same firmware with that int8 policy, compiled for the
# host, replaying the recorded episode's inputs (evade-firmware-replay-int8; firmware_m4_int8_qemu
# requires the target's golden, replay and filter lines to equal its). The recording is of the
# float policy, so its SIL hash does not apply (replay.hpp, recorded_policy).
evade_firmware_library(evade_firmware_int8 ${name})
evade_firmware_replay(evade-firmware-replay-int8 evade_firmware_int8 ${name})
# The M7 firmware images link the shipped model generated in fma with panels of 16 (the same bits
# as the host firmware's evade_shipped_policy_fma and its recorded SIL episode: the panel width
# never changes an output bit): 16 accumulators stay in FPv5's 32 single-precision registers, 32
# spill, and each multiply-add is one vfma.f32 (docs/firmware.md).
set(EVADE_M7_FIRMWARE_POLICY_NAME evade_m7_policy_fma16)
get_target_property(EVADE_M7_FIRMWARE_POLICY_DIR ${EVADE_M7_FIRMWARE_POLICY_NAME} EVADE_POLICY_DIR)
string(REPLACE ";" "," EVADE_M7_POLICY_VARIANTS_ARG "${EVADE_M7_POLICY_VARIANTS}")
ExternalProject_Add(firmware_m7
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/m7
  BINARY_DIR ${EVADE_M7_BINARY_DIR}
  CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/arm-none-eabi-cortex-m7.cmake
             -DCMAKE_BUILD_TYPE=Release
             -DEVADE_SOURCE_DIR=${PROJECT_SOURCE_DIR}
             -DEVADE_POLICY_DIR=${EVADE_M7_FIRMWARE_POLICY_DIR}
             -DEVADE_POLICY_NAME=${EVADE_M7_FIRMWARE_POLICY_NAME}
             -DEVADE_RECORDING_DIR=${EVADE_FIRMWARE_RECORDING_DIR}
             -DEVADE_M7_POLICY_VARIANTS=${EVADE_M7_POLICY_VARIANTS_ARG}
  BUILD_ALWAYS ON  # its sources are this tree's: let its own build decide what is out of date
  INSTALL_COMMAND ""
  DEPENDS evade_shipped_policy evade_firmware_recording evade_m7_policy_sources)

if(EVADE_BUILD_TESTS)
  include(${PROJECT_SOURCE_DIR}/tests/firmware_m7.cmake)
endif()
