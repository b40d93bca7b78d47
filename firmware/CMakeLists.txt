# firmware/: the controller application (docs/firmware.md).
#   evade_firmware          the application code for the host, with the shipped generated policy
#   evade-firmware-record   records a host SIL episode's HAL inputs (build time, for the replay)
#   evade-firmware-replay   the on-target checks (golden vectors, recorded episode) on the host
#   firmware_m7             the Cortex-M7 images (ExternalProject, own toolchain), if installed
# The SIL controller (`evade eval --controller firmware:...`, train/controllers/firmware_controller.cpp)
# is added to evade_train from here, because it needs the firmware targets defined below.

# The generated policy the firmware links: the shipped model in the fma arithmetic
# (models/CMakeLists.txt), whose bits the Cortex-M7 images (panels of 16) share; fma halves the
# M7's instructions per cycle against strict (docs/firmware.md) and gives the same closed-loop
# rates on the benchmark (docs/arithmetic.md).
set(EVADE_FIRMWARE_POLICY evade_shipped_policy_fma)
get_target_property(EVADE_FIRMWARE_POLICY_DIR ${EVADE_FIRMWARE_POLICY} EVADE_POLICY_DIR)
get_target_property(EVADE_FIRMWARE_POLICY_NAME ${EVADE_FIRMWARE_POLICY} EVADE_POLICY_NAME)

# The application code for the host, bound to the generated policy target `policy_target`.
function(evade_firmware_library target policy_target)
  get_target_property(policy_name ${policy_target} EVADE_POLICY_NAME)
  add_library(${target} STATIC ${PROJECT_SOURCE_DIR}/firmware/src/firmware.cpp)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/firmware/include)
  target_link_libraries(${target} PUBLIC evade::runtime ${policy_target})
  target_compile_definitions(${target} PUBLIC EVADE_FIRMWARE_POLICY_NS=${policy_name}
                             "EVADE_FIRMWARE_POLICY_HEADER=\"${policy_name}.hpp\"")
  # The application is embedded code on the host too: no exceptions, no RTTI.
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  evade_warnings(${target})
endfunction()
evade_firmware_library(evade_firmware ${EVADE_FIRMWARE_POLICY})
add_library(evade::firmware ALIAS evade_firmware)

if(EVADE_BUILD_TESTS)
  include(${PROJECT_SOURCE_DIR}/tests/firmware_tests.cmake)  # SIL and M7 tests only with train
endif()
if(NOT EVADE_BUILD_TRAIN)
  message(STATUS "firmware: EVADE_BUILD_TRAIN is OFF: no SIL, no recorded episode, no Cortex-M7 image")
  return()
endif()

# Host SIL: the HAL on the MuJoCo benchmark environment, and the firmware controller of evade eval.
add_library(evade_firmware_sil INTERFACE)
target_include_directories(evade_firmware_sil INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/sil)
target_link_libraries(evade_firmware_sil INTERFACE evade_firmware)
target_sources(evade_train PRIVATE ${PROJECT_SOURCE_DIR}/train/controllers/firmware_controller.cpp)
target_link_libraries(evade_train PUBLIC evade_firmware_sil)

find_package(CLI11 REQUIRED)
add_executable(evade-firmware-record record/record_episode.cpp)
target_include_directories(evade-firmware-record PRIVATE replay)
target_link_libraries(evade-firmware-record PRIVATE evade::train CLI11::CLI11)
evade_warnings(evade-firmware-record)

# The recorded episode, made at build time (small: ~240 cycles x 64 bytes).
set(EVADE_FIRMWARE_APF ${PROJECT_SOURCE_DIR}/models/apf_combined.json)
set(EVADE_FIRMWARE_PLANNING_FILTER ${PROJECT_SOURCE_DIR}/models/safety_filter_planning.json)
set(EVADE_FIRMWARE_RECORDING_DIR ${CMAKE_CURRENT_BINARY_DIR}/recording)
set(recording ${EVADE_FIRMWARE_RECORDING_DIR}/firmware_recording.hpp)
add_custom_command(
  OUTPUT ${recording}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${EVADE_FIRMWARE_RECORDING_DIR}
  COMMAND evade-firmware-record --apf ${EVADE_FIRMWARE_APF}
          --planning-filter ${EVADE_FIRMWARE_PLANNING_FILTER} --dataset 2d --cycles 200
          --clearance 0.1 --out ${recording}
  DEPENDS evade-firmware-record ${EVADE_FIRMWARE_APF} ${EVADE_FIRMWARE_PLANNING_FILTER}
  COMMENT "evade-firmware-record: host SIL episode for the on-target replay"
  VERBATIM)
add_custom_target(evade_firmware_recording DEPENDS ${recording})

# The on-target checks on the host, for a firmware library built with the policy POLICY_NAME.
function(evade_firmware_replay target firmware_library policy_name)
  set(replay ${PROJECT_SOURCE_DIR}/firmware/replay)
  add_executable(${target} ${replay}/replay.cpp ${replay}/recording_config.cpp
                 ${replay}/host_main.cpp ${recording})
  target_include_directories(${target} PRIVATE ${replay} ${EVADE_FIRMWARE_RECORDING_DIR})
  target_compile_definitions(${target} PRIVATE
    "EVADE_FIRMWARE_POLICY_GOLDEN_HEADER=\"${policy_name}_golden.hpp\"")
  target_link_libraries(${target} PRIVATE ${firmware_library})
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  evade_warnings(${target})
endfunction()
evade_firmware_replay(evade-firmware-replay evade_firmware ${EVADE_FIRMWARE_POLICY_NAME})

# The application image's scripted QEMU run on the host (replay/app_script.hpp).
add_executable(evade-firmware-app-script replay/app_script_host.cpp replay/recording_config.cpp
               ${recording})
target_include_directories(evade-firmware-app-script PRIVATE replay ${EVADE_FIRMWARE_RECORDING_DIR})
target_link_libraries(evade-firmware-app-script PRIVATE evade_firmware)
target_compile_options(evade-firmware-app-script PRIVATE -fno-exceptions -fno-rtti)
evade_warnings(evade-firmware-app-script)

include(m7/ExternalM7.cmake)
