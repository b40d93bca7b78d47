# RTDE for UR e-Series (issue 19; docs/ur_rtde.md): protocol, client/server, the fuzz corpora's
# replay, and the evade-ur + evade-ursim loopback tests.
evade_add_test(test_rtde_package
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_rtde_package.cpp
  LIBS evade::rtde)

foreach(target rtde_package perception_packet)
  add_executable(fuzz_${target}_replay ${PROJECT_SOURCE_DIR}/firmware/rtde/fuzz_${target}.cpp
                                       fuzz_replay_main.cpp)
  target_link_libraries(fuzz_${target}_replay PRIVATE evade::rtde)
  evade_warnings(fuzz_${target}_replay)
  add_test(NAME fuzz_corpus_${target}
    COMMAND fuzz_${target}_replay ${EVADE_FUZZ_CORPUS}/${target})
endforeach()

evade_add_test(test_rtde_client_server
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_rtde_client_server.cpp
  LIBS evade::rtde)
