# Firmware tests (issue 7; docs/firmware.md), included from firmware/CMakeLists.txt.
find_package(GTest REQUIRED)
include(GoogleTest)

evade_add_test(test_firmware
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_firmware.cpp
  LIBS evade_firmware)

if(EVADE_BUILD_TRAIN)
  # SIL: evade eval --controller firmware:... equals policy+apf:... episode by episode.
  evade_add_test(test_firmware_sil
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_firmware_sil.cpp
    LIBS evade::train)
  add_dependencies(test_firmware_sil evade evade-model)

  # The on-target checks on the host: golden vectors and the recorded SIL episode.
  add_test(NAME firmware_replay_host COMMAND evade-firmware-replay)
endif()
