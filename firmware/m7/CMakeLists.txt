# The Cortex-M7 images, built with cmake/arm-none-eabi-cortex-m7.cmake as an ExternalProject of
# the main build (firmware/m7/ExternalM7.cmake passes the paths below):
#   evade_fw_m7_check.elf   golden vectors + recorded host episode, for QEMU mps2-an500
#   evade_fw_m7_app.elf     the application (100 Hz loop on a board HAL): size and stack report
#   evade_fw_m7_app_script.elf  the application with a scripted HAL input, for QEMU mps2-an500
#   evade_fw_m7_heap_canary.elf (not built by default) allocates: must FAIL to link
#   evade_fw_m7_policy_NAME.elf  one generated policy alone (golden vectors, instructions per
#                                controller_step), for each DIR:NAME of EVADE_M7_POLICY_VARIANTS
#   evade_fw_m4_policy_NAME.elf  the fma ones (float fma/16, int8 fma/12) built for a
#                                Cortex-M4F, for QEMU mps2-an386
cmake_minimum_required(VERSION 3.25)
project(evade_firmware_m7 C CXX ASM)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

foreach(var EVADE_SOURCE_DIR EVADE_POLICY_DIR EVADE_POLICY_NAME EVADE_RECORDING_DIR)
  if(NOT ${var})
    message(FATAL_ERROR "firmware/m7: ${var} is not set (build through the main project)")
  endif()
endforeach()
set(fw ${EVADE_SOURCE_DIR}/firmware)
find_program(EVADE_ARM_SIZE arm-none-eabi-size REQUIRED)

# -O3: 29 % fewer instructions per control cycle than -O2 (the network's inner loops), +8 KB of
# code; the output bits are the same at every level (docs/arithmetic.md). -fstack-usage and -fcallgraph-info=su give the .su/.ci files that
# scripts/stack_usage.py sums along the call graph.
add_compile_options(-O3 -g -fstack-usage -fcallgraph-info=su)
set(warnings -Wall -Wextra -Wpedantic -Wshadow -Werror)

add_library(m7_firmware OBJECT ${fw}/src/firmware.cpp ${EVADE_POLICY_DIR}/${EVADE_POLICY_NAME}.cpp
                               ${fw}/replay/recording_config.cpp)
target_include_directories(m7_firmware PUBLIC ${EVADE_SOURCE_DIR}/runtime/include ${fw}/include
                                              ${EVADE_POLICY_DIR} ${fw}/replay ${EVADE_RECORDING_DIR})
target_compile_definitions(m7_firmware PUBLIC
  EVADE_FIRMWARE_POLICY_NS=${EVADE_POLICY_NAME}
  "EVADE_FIRMWARE_POLICY_HEADER=\"${EVADE_POLICY_NAME}.hpp\""
  "EVADE_FIRMWARE_POLICY_GOLDEN_HEADER=\"${EVADE_POLICY_NAME}_golden.hpp\"")
target_compile_options(m7_firmware PRIVATE ${warnings})

add_library(m7_board OBJECT startup.S board.cpp semihosting.cpp)
target_compile_options(m7_board PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${warnings}>)

# No heap: every allocation entry point is wrapped to an undefined symbol, so a reference to any
# of them fails the link ("undefined reference to `__wrap_malloc'"). tests/firmware_m7.cmake also
# checks the final images' symbols, and that the canary below does fail.
set(heap_symbols malloc free calloc realloc memalign aligned_alloc posix_memalign
    _malloc_r _free_r _calloc_r _realloc_r _memalign_r sbrk _sbrk _sbrk_r
    _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t
    __cxa_allocate_exception)
set(no_heap_link_options)
foreach(s ${heap_symbols})
  list(APPEND no_heap_link_options "-Wl,--wrap=${s}")
endforeach()

function(m7_image name)
  add_executable(${name}.elf ${ARGN} $<TARGET_OBJECTS:m7_firmware> $<TARGET_OBJECTS:m7_board>)
  target_include_directories(${name}.elf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name}.elf PRIVATE m7_firmware)
  target_compile_options(${name}.elf PRIVATE ${warnings})
  target_link_options(${name}.elf PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map ${no_heap_link_options})
  set_target_properties(${name}.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
  add_custom_command(TARGET ${name}.elf POST_BUILD COMMAND ${EVADE_ARM_SIZE} $<TARGET_FILE:${name}.elf>)
endfunction()

m7_image(evade_fw_m7_check check_main.cpp ${fw}/replay/replay.cpp)
m7_image(evade_fw_m7_app app_main.cpp)
# The same application with scripted drivers (replay/app_script.hpp), run in QEMU by CTest.
m7_image(evade_fw_m7_app_script app_main.cpp)
target_compile_definitions(evade_fw_m7_app_script.elf PRIVATE EVADE_FW_APP_SCRIPT)
m7_image(evade_fw_m7_heap_canary heap_canary.cpp)

# The policy images: policy_main.cpp + one generated policy + the board, no firmware.
string(REPLACE "," ";" policy_variants "${EVADE_M7_POLICY_VARIANTS}")
foreach(variant ${policy_variants})
  string(REGEX REPLACE ":[^:]*$" "" dir "${variant}")
  string(REGEX REPLACE "^.*:" "" name "${variant}")
  set(image evade_fw_m7_policy_${name}.elf)
  add_executable(${image} policy_main.cpp ${dir}/${name}.cpp $<TARGET_OBJECTS:m7_board>)
  target_include_directories(${image} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${fw}/replay ${dir}
                                              ${EVADE_SOURCE_DIR}/runtime/include)
  target_compile_definitions(${image} PRIVATE EVADE_FIRMWARE_POLICY_NS=${name}
                             "EVADE_FIRMWARE_POLICY_GOLDEN_HEADER=\"${name}_golden.hpp\"")
  target_compile_options(${image} PRIVATE ${warnings})
  target_link_options(${image} PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld
                      ${no_heap_link_options})
  set_target_properties(${image} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
endforeach()

# The same policy images for a Cortex-M4F (FPv4-SP: single precision only, with vfma.f32), for
# QEMU mps2-an386, which shares the AN500's memory map (hw/arm/mps2.c): the later -mcpu/-mfpu
# override the toolchain file's. Float32 weights take 614 KB; the int8 one
# (evade_m7_policy_int8_fma12) fits the M4F's 256 KiB of flash (firmware_m4_int8_image).
set(m4_flags -mcpu=cortex-m4 -mfpu=fpv4-sp-d16)
add_library(m4_board OBJECT startup.S board.cpp semihosting.cpp)
target_compile_options(m4_board PRIVATE ${m4_flags} $<$<COMPILE_LANGUAGE:CXX>:${warnings}>)
foreach(variant ${policy_variants})
  string(REGEX REPLACE ":[^:]*$" "" dir "${variant}")
  string(REGEX REPLACE "^.*:" "" name "${variant}")
  if(NOT name MATCHES "fma[0-9]+$")  # the fma profiles a Cortex-M4F would run (float, int8)
    continue()
  endif()
  set(image evade_fw_m4_policy_${name}.elf)
  add_executable(${image} policy_main.cpp ${dir}/${name}.cpp $<TARGET_OBJECTS:m4_board>)
  target_include_directories(${image} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${fw}/replay ${dir}
                                              ${EVADE_SOURCE_DIR}/runtime/include)
  target_compile_definitions(${image} PRIVATE EVADE_FIRMWARE_POLICY_NS=${name}
                             "EVADE_FIRMWARE_POLICY_GOLDEN_HEADER=\"${name}_golden.hpp\"")
  target_compile_options(${image} PRIVATE ${m4_flags} ${warnings})
  target_link_options(${image} PRIVATE ${m4_flags} -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld
                      ${no_heap_link_options})
  set_target_properties(${image} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
endforeach()
# The application (app_main.cpp: firmware, supervisor, board HAL) for a Cortex-M4F with the int8
# policy variant (evade_m7_policy_int8_fma12): its flash, RAM and stack against the M4F goals
# (firmware_m4_int8_app_image, firmware_m4_int8_app_stack); and the same firmware in a check
# image (evade_fw_m4_check_int8.elf, QEMU mps2-an386): golden vectors and the recorded episode's
# inputs, compared with the host's evade-firmware-replay-int8 (firmware_m4_int8_qemu).
set(int8_dir "")
foreach(variant ${policy_variants})
  if(variant MATCHES "^(.*):(evade_m7_policy_int8_fma[0-9]+)$")
    set(int8_dir "${CMAKE_MATCH_1}")
    set(int8_name "${CMAKE_MATCH_2}")
  endif()
endforeach()
if(int8_dir)
  add_library(m4_firmware_int8 OBJECT ${fw}/src/firmware.cpp ${int8_dir}/${int8_name}.cpp
                                      ${fw}/replay/recording_config.cpp)
  target_include_directories(m4_firmware_int8 PUBLIC ${EVADE_SOURCE_DIR}/runtime/include
                             ${fw}/include ${int8_dir} ${fw}/replay ${EVADE_RECORDING_DIR})
  target_compile_definitions(m4_firmware_int8 PUBLIC
    EVADE_FIRMWARE_POLICY_NS=${int8_name}
    "EVADE_FIRMWARE_POLICY_HEADER=\"${int8_name}.hpp\""
    "EVADE_FIRMWARE_POLICY_GOLDEN_HEADER=\"${int8_name}_golden.hpp\"")
  target_compile_options(m4_firmware_int8 PRIVATE ${m4_flags} ${warnings})
  function(m4_int8_image name)
    add_executable(${name}.elf ${ARGN} $<TARGET_OBJECTS:m4_firmware_int8> $<TARGET_OBJECTS:m4_board>)
    target_include_directories(${name}.elf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name}.elf PRIVATE m4_firmware_int8)
    target_compile_options(${name}.elf PRIVATE ${m4_flags} ${warnings})
    target_link_options(${name}.elf PRIVATE ${m4_flags} -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld
                        ${no_heap_link_options})
    set_target_properties(${name}.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
  endfunction()
  m4_int8_image(evade_fw_m4_app_int8 app_main.cpp)
  m4_int8_image(evade_fw_m4_check_int8 check_main.cpp ${fw}/replay/replay.cpp)
endif()
set_target_properties(evade_fw_m7_heap_canary.elf PROPERTIES EXCLUDE_FROM_ALL ON)
