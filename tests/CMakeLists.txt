# GoogleTest suite, run by CTest. Each area keeps its list in its own file.
find_package(GTest REQUIRED)
include(GoogleTest)
include(skipped_test.cmake)  # evade_add_skipped_test()

# Scratch files of the tests (testing::TempDir()) live in the build tree, not in a shared /tmp:
# two build trees tested at the same time (a fresh clone beside a working copy, say) then never
# write to the same paths.
set(EVADE_TEST_TMPDIR ${CMAKE_BINARY_DIR}/test_tmp)
file(MAKE_DIRECTORY ${EVADE_TEST_TMPDIR})

# evade_add_test(NAME SOURCES ... LIBS ...): one gtest binary, tests discovered by CTest.
function(evade_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${name} PRIVATE EVADE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                             EVADE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  evade_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "TEST_TMPDIR=${EVADE_TEST_TMPDIR}")
endfunction()

include(runtime_tests.cmake)
if(EVADE_BUILD_TRAIN)
  include(train_tests.cmake)
  include(motion_tests.cmake)
  include(kill_and_datasheet_tests.cmake)
  include(sweep_tests.cmake)  # python/evade/sweep against SQLite and PostgreSQL
endif()
include(model_file_tests.cmake OPTIONAL)
include(codegen_tests.cmake)
include(apf_tests.cmake)
include(fuzz_corpus.cmake)
include(rtde_tests.cmake)
