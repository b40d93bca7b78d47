# Cortex-M7 tests (issue 7; docs/firmware.md), included from firmware/m7/ExternalM7.cmake when
# the Arm toolchain is found. QEMU-run tests need qemu-system-arm (scripts/setup.sh installs it).
set(m7 ${EVADE_M7_BINARY_DIR})
find_program(EVADE_ARM_SIZE arm-none-eabi-size REQUIRED)
find_program(EVADE_ARM_NM arm-none-eabi-nm REQUIRED)
find_program(EVADE_ARM_OBJDUMP arm-none-eabi-objdump REQUIRED)
find_program(EVADE_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)  # the system Python
if(NOT EVADE_PYTHON3)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(EVADE_PYTHON3 ${Python3_EXECUTABLE})
endif()

# Sizes against the goals; no allocation symbol or libm call in any image, and fused multiply-adds
# only in the dense layers of the fma policy the images link (ExternalM7.cmake).
add_test(NAME firmware_m7_image
  COMMAND ${CMAKE_COMMAND} -DSIZE=${EVADE_ARM_SIZE} -DNM=${EVADE_ARM_NM} -DOBJDUMP=${EVADE_ARM_OBJDUMP}
          -DAPP=${m7}/evade_fw_m7_app.elf -DIMAGES=${m7}/evade_fw_m7_app.elf,${m7}/evade_fw_m7_check.elf
          "-DFMA_FUNCTIONS=${EVADE_M7_FIRMWARE_POLICY_NAME}L[0-9]+(layer[0-9]+|mu_head)EPKfPf$"
          -P ${CMAKE_CURRENT_LIST_DIR}/firmware_m7_image.cmake)

# Worst-case stack of the application (main + the deepest interrupt), from -fcallgraph-info=su.
add_test(NAME firmware_m7_stack
  COMMAND ${EVADE_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/stack_usage.py
          --ci-dir ${m7}/CMakeFiles/evade_fw_m7_app.elf.dir --ci-dir ${m7}/CMakeFiles/m7_firmware.dir
          --ci-dir ${m7}/CMakeFiles/m7_board.dir --elf ${m7}/evade_fw_m7_app.elf
          --objdump ${EVADE_ARM_OBJDUMP} --root main --isr SysTick_Handler --isr Fault_Handler
          --limit 4096)

# The Cortex-M4F image of the int8 policy (models/policy_int8.safetensors, fma/12, with its golden
# vectors and check code) against the M4F goals: flash <= 256 KiB, static RAM < 16 KiB, worst-case
# stack <= 4 KiB (issue 16; its golden bits are checked in QEMU by firmware_m7_policy_qemu).
set(m4_int8 evade_fw_m4_policy_evade_m7_policy_int8_fma12.elf)
add_test(NAME firmware_m4_int8_image
  COMMAND ${CMAKE_COMMAND} -DSIZE=${EVADE_ARM_SIZE} -DNM=${EVADE_ARM_NM} -DOBJDUMP=${EVADE_ARM_OBJDUMP}
          -DAPP=${m7}/${m4_int8} -DFLASH_LIMIT=262144 "-DLABEL=Cortex-M4F int8 policy image"
          -P ${CMAKE_CURRENT_LIST_DIR}/firmware_m7_image.cmake)
add_test(NAME firmware_m4_int8_stack
  COMMAND ${EVADE_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/stack_usage.py
          --ci-dir ${m7}/CMakeFiles/${m4_int8}.dir --ci-dir ${m7}/CMakeFiles/m4_board.dir
          --elf ${m7}/${m4_int8} --objdump ${EVADE_ARM_OBJDUMP} --root main
          --isr SysTick_Handler --isr Fault_Handler --limit 4096)

# The application (firmware, supervisor, board HAL) built for the M4F with that int8 policy:
# the same goals for the whole image (firmware/m7/CMakeLists.txt, evade_fw_m4_app_int8.elf).
add_test(NAME firmware_m4_int8_app_image
  COMMAND ${CMAKE_COMMAND} -DSIZE=${EVADE_ARM_SIZE} -DNM=${EVADE_ARM_NM} -DOBJDUMP=${EVADE_ARM_OBJDUMP}
          -DAPP=${m7}/evade_fw_m4_app_int8.elf -DFLASH_LIMIT=262144
          "-DLABEL=Cortex-M4F application image, int8 policy"
          -P ${CMAKE_CURRENT_LIST_DIR}/firmware_m7_image.cmake)
add_test(NAME firmware_m4_int8_app_stack
  COMMAND ${EVADE_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/stack_usage.py
          --ci-dir ${m7}/CMakeFiles/evade_fw_m4_app_int8.elf.dir
          --ci-dir ${m7}/CMakeFiles/m4_firmware_int8.dir --ci-dir ${m7}/CMakeFiles/m4_board.dir
          --elf ${m7}/evade_fw_m4_app_int8.elf --objdump ${EVADE_ARM_OBJDUMP} --root main
          --isr SysTick_Handler --isr Fault_Handler --limit 4096)

# The no-heap link options must catch an allocation: this image must fail to link, for that reason.
add_test(NAME firmware_m7_heap_canary
  COMMAND ${CMAKE_COMMAND} --build ${m7} --target evade_fw_m7_heap_canary.elf)
set_tests_properties(firmware_m7_heap_canary PROPERTIES
  PASS_REGULAR_EXPRESSION "undefined reference to `__wrap_malloc'")

if(EVADE_QEMU_ARM)
  add_test(NAME firmware_m7_qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${EVADE_QEMU_ARM} -DELF=${m7}/evade_fw_m7_check.elf
            -DHOST_REPLAY=$<TARGET_FILE:evade-firmware-replay>
            -P ${CMAKE_CURRENT_LIST_DIR}/firmware_m7_qemu.cmake)
  set_tests_properties(firmware_m7_qemu PROPERTIES TIMEOUT 600)
  # The Cortex-M4F check image with the int8 policy (QEMU mps2-an386) against the same firmware and
  # policy on the host, over the recorded episode's inputs (its SIL hash is the float policy's).
  add_test(NAME firmware_m4_int8_qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${EVADE_QEMU_ARM} -DELF=${m7}/evade_fw_m4_check_int8.elf
            -DHOST_REPLAY=$<TARGET_FILE:evade-firmware-replay-int8> -DMACHINE=mps2-an386
            "-DLABEL=Cortex-M4F, int8 policy" -DNAME=firmware_m4_int8_qemu
            -P ${CMAKE_CURRENT_LIST_DIR}/firmware_m7_qemu.cmake)
  set_tests_properties(firmware_m4_int8_qemu PROPERTIES TIMEOUT 600)
  # The application image itself (SysTick loop, board HAL) on a scripted input.
  add_test(NAME firmware_m7_app_qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${EVADE_QEMU_ARM} -DELF=${m7}/evade_fw_m7_app_script.elf
            -DHOST=$<TARGET_FILE:evade-firmware-app-script>
            -P ${CMAKE_CURRENT_LIST_DIR}/firmware_m7_app_qemu.cmake)
  set_tests_properties(firmware_m7_app_qemu PROPERTIES TIMEOUT 600)
  # The generated policy alone in each profile of EVADE_M7_POLICY_VARIANTS (ExternalM7.cmake).
  set(policy_images "")
  foreach(variant ${EVADE_M7_POLICY_VARIANTS})
    string(REGEX REPLACE "^.*:" "" name "${variant}")
    list(APPEND policy_images ${m7}/evade_fw_m7_policy_${name}.elf)
    if(name MATCHES "fma[0-9]+$")  # as firmware/m7/CMakeLists.txt: the M4F images
      list(APPEND policy_images ${m7}/evade_fw_m4_policy_${name}.elf)
    endif()
  endforeach()
  string(REPLACE ";" "," policy_images "${policy_images}")
  add_test(NAME firmware_m7_policy_qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${EVADE_QEMU_ARM} -DNM=${EVADE_ARM_NM}
            -DOBJDUMP=${EVADE_ARM_OBJDUMP} -DIMAGES=${policy_images}
            -P ${CMAKE_CURRENT_LIST_DIR}/firmware_m7_policy_qemu.cmake)
  set_tests_properties(firmware_m7_policy_qemu PROPERTIES TIMEOUT 300)
else()
  message(STATUS "firmware: qemu-system-arm not found: firmware_m7_qemu reports SKIPPED "
                 "(scripts/setup.sh installs qemu-system-arm)")
  foreach(t firmware_m7_qemu firmware_m4_int8_qemu firmware_m7_app_qemu firmware_m7_policy_qemu)
    evade_add_skipped_test(${t} "qemu-system-arm not found (apt-get install qemu-system-arm)")
  endforeach()
endif()
