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

if(EVADE_BUILD_TRAIN)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  # A client written from the public RTDE description (standard-library Python), not from
  # evade's C++, drives evade-ursim: recipes, NOT_FOUND, IN_USE, the program, a command, a stop.
  add_test(NAME rtde_independent_client
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/rtde_independent_client.py
            --ursim $<TARGET_FILE:evade-ursim>
            --program ${PROJECT_SOURCE_DIR}/firmware/ur/evade_control.script)
  set_tests_properties(rtde_independent_client PROPERTIES TIMEOUT 60)

  evade_add_test(test_ur_contract
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ur_contract.cpp
    LIBS evade_ur)

  # evade-ur + evade-ursim on loopback (tests/rtde_loopback.py: what each scenario checks).
  # The 200-episode lockstep run and the 10-minute free-running run are documented commands
  # (docs/ur_rtde.md), not tests.
  foreach(scenario lockstep freerun kill-server kill-client ctrl-c bad-udp stale-udp
                   protective-stop in-use refusals)
    add_test(NAME rtde_loopback_${scenario}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/rtde_loopback.py
              --bin ${CMAKE_BINARY_DIR}/bin --source ${PROJECT_SOURCE_DIR} ${scenario}
              --episodes 5 --seconds 4)
    set_tests_properties(rtde_loopback_${scenario} PROPERTIES TIMEOUT 90
      ENVIRONMENT "TEST_TMPDIR=${EVADE_TEST_TMPDIR}")
  endforeach()
  # The free-running scenario runs in real time: beside another test on a loaded 2-core machine
  # evade-ursim was once descheduled for 105 ms, and evade-ur then stopped as it must (no state
  # package for 100 ms). It runs alone, so the check is of the mechanism, not of the neighbours.
  set_tests_properties(rtde_loopback_freerun PROPERTIES RUN_SERIAL TRUE)
  # Lockstep under the camera profile: measurements sent as they arrive (late, 30 Hz, some lost),
  # and a supervisor watchdog (0.07 s) that the camera's 40-73 ms ages trip on part of the cycles,
  # so the episodes equal the host SIL's only if every stamp reaches the firmware as there.
  add_test(NAME rtde_loopback_lockstep_camera
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/rtde_loopback.py
            --bin ${CMAKE_BINARY_DIR}/bin --source ${PROJECT_SOURCE_DIR} lockstep
            --episodes 10 --perception camera --obstacle-age 0.07)
  set_tests_properties(rtde_loopback_lockstep_camera PROPERTIES TIMEOUT 90
    ENVIRONMENT "TEST_TMPDIR=${EVADE_TEST_TMPDIR}")
endif()
