# pytest suite of the Python package (tests/python/, docs/python.md), included from
# python/CMakeLists.txt. One CTest test per file, run by the interpreter the package is built for
# with the build tree's package on PYTHONPATH; a file needing a missing module is registered as a
# visible skip (a failure under CI=true: scripts/setup.sh installs them).
set(EVADE_PYTEST_DIR ${PROJECT_SOURCE_DIR}/tests/python)
set(EVADE_PYTEST_ENV
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
    "EVADE_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
    "EVADE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "TEST_TMPDIR=${EVADE_TEST_TMPDIR}"
    "PYTHONDONTWRITEBYTECODE=1")

# evade_python_module_found(MODULE VAR): VAR is TRUE if the interpreter imports MODULE.
function(evade_python_module_found module var)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import ${module}" RESULT_VARIABLE rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(${var} TRUE PARENT_SCOPE)
  else()
    set(${var} FALSE PARENT_SCOPE)
  endif()
endfunction()

evade_python_module_found(pytest EVADE_HAVE_PYTEST)
evade_python_module_found(numpy EVADE_HAVE_NUMPY)
evade_python_module_found(torch EVADE_HAVE_TORCH)

file(GLOB evade_pytest_files CONFIGURE_DEPENDS ${EVADE_PYTEST_DIR}/test_*.py)
foreach(file IN LISTS evade_pytest_files)
  get_filename_component(stem ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "python_" test_name ${stem})
  set(missing "")
  if(NOT EVADE_HAVE_PYTEST)
    set(missing "python3-pytest")
  elseif(NOT EVADE_HAVE_NUMPY)
    set(missing "python3-numpy")
  elseif(stem MATCHES "torch" AND NOT EVADE_HAVE_TORCH)
    set(missing "python3-torch")
  endif()
  if(missing)
    evade_add_skipped_test(${test_name} "${missing} is not installed for ${Python_EXECUTABLE}")
    continue()
  endif()
  add_test(NAME ${test_name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -rs ${file}
           WORKING_DIRECTORY ${EVADE_PYTEST_DIR})
  set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "${EVADE_PYTEST_ENV}")
endforeach()
