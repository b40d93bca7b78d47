# python/evade/sweep (docs/sweeps.md) with the real engines: `python3 -m evade.sweep` driving
# `evade train` and `evade eval` as subprocesses, against SQLite and a throw-away PostgreSQL
# server on 127.0.0.1 (tests/python_sweep/conftest.py starts and stops it). The package is run
# without the native extension (conftest.py links evade/sweep alone into a scratch package).
#
# Not in the sanitizer build: the code under test is Python (not instrumented), the C++ it runs
# is `evade train`/`evade eval`, which the GoogleTest suite covers under ASan (test_train_kill
# kills and resumes a real `evade train`), and instrumented trainers would stretch the
# kill-and-retry timing for nothing.
if(EVADE_SANITIZE)
  return()
endif()
set(EVADE_SWEEP_TEST_ENV
    "EVADE_BIN=${CMAKE_BINARY_DIR}/bin/evade" "TEST_TMPDIR=${EVADE_TEST_TMPDIR}"
    "PYTHONDONTWRITEBYTECODE=1")
# Debian's interpreter: it sees python3-optuna, python3-psycopg2 and pytest (a pyenv one would not).
find_program(EVADE_SWEEP_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(sweep_pytest ${EVADE_SWEEP_PYTHON} -m pytest -q -p no:cacheprovider)
file(GLOB EVADE_PG_INITDB /usr/lib/postgresql/*/bin/initdb)
set(sweep_py_missing 1)
if(EVADE_SWEEP_PYTHON)
  execute_process(COMMAND ${EVADE_SWEEP_PYTHON} -c "import optuna, psycopg2, pytest"
                  RESULT_VARIABLE sweep_py_missing OUTPUT_QUIET ERROR_QUIET)
endif()
if(sweep_py_missing)
  foreach(t sweep_errors sweep_objectives sweep_sigterm_sqlite sweep_kill_retry_sqlite
            sweep_kill_retry_postgresql)
    evade_add_skipped_test(${t} "needs python3-optuna, python3-psycopg2, python3-pytest")
  endforeach()
  return()
endif()
add_test(NAME sweep_errors
         COMMAND ${sweep_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/python_sweep/test_sweep_errors.py)
add_test(NAME sweep_objectives
         COMMAND ${sweep_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/python_sweep/test_sweep_objectives.py)
add_test(NAME sweep_sigterm_sqlite
         COMMAND ${sweep_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/python_sweep/test_sweep_sigterm.py)
add_test(NAME sweep_kill_retry_sqlite
         COMMAND ${sweep_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/python_sweep/test_sweep_kill_retry.py
                 -k sqlite)
if(EVADE_PG_INITDB)
  add_test(NAME sweep_kill_retry_postgresql
           COMMAND ${sweep_pytest}
                   ${CMAKE_CURRENT_SOURCE_DIR}/python_sweep/test_sweep_kill_retry.py -k postgresql)
else()
  evade_add_skipped_test(sweep_kill_retry_postgresql
                         "needs the PostgreSQL server (initdb, pg_ctl: package postgresql)")
endif()
set_tests_properties(sweep_errors sweep_objectives sweep_sigterm_sqlite sweep_kill_retry_sqlite
                     PROPERTIES ENVIRONMENT "${EVADE_SWEEP_TEST_ENV}" TIMEOUT 300)
if(EVADE_PG_INITDB)
  set_tests_properties(sweep_kill_retry_postgresql PROPERTIES ENVIRONMENT "${EVADE_SWEEP_TEST_ENV}"
                       TIMEOUT 300)
endif()
