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
              firmware_m7_app_qemu)
      evade_add_skipped_test(${t} "arm-none-eabi-g++ not found (apt-get install gcc-arm-none-eabi)")
    endforeach()
  endif()
  return()
endif()
include(ExternalProject)
set(EVADE_M7_BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/m7)
ExternalProject_Add(firmware_m7
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/m7
  BINARY_DIR ${EVADE_M7_BINARY_DIR}
  CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/arm-none-eabi-cortex-m7.cmake
             -DCMAKE_BUILD_TYPE=Release
             -DEVADE_SOURCE_DIR=${PROJECT_SOURCE_DIR}
             -DEVADE_POLICY_DIR=${EVADE_FIRMWARE_POLICY_DIR}
             -DEVADE_POLICY_NAME=${EVADE_FIRMWARE_POLICY_NAME}
             -DEVADE_RECORDING_DIR=${EVADE_FIRMWARE_RECORDING_DIR}
  BUILD_ALWAYS ON  # its sources are this tree's: let its own build decide what is out of date
  INSTALL_COMMAND ""
  DEPENDS ${EVADE_FIRMWARE_POLICY} evade_firmware_recording)

if(EVADE_BUILD_TESTS)
  include(${PROJECT_SOURCE_DIR}/tests/firmware_m7.cmake)
endif()
