# python/: the Python package `evade` (docs/python.md): pybind11 bindings over train/, codegen/
# and runtime/ (src/, one concept per file) and the pure-Python modules (evade/, subpackages
# included). The build tree's python/ directory is the package root:
#   PYTHONPATH=BUILD/python /usr/bin/python3 -c "import evade"
# `cmake --install` puts the package into the interpreter's site-packages.
#
# Not built under EVADE_SANITIZE: an ASan-instrumented extension cannot be loaded by the
# uninstrumented interpreter unless libasan is preloaded (LD_PRELOAD), so the sanitizer CI run
# covers the C++ behind the bindings through the GoogleTest suite instead.
if(EVADE_SANITIZE OR NOT EVADE_BUILD_TRAIN)
  message(STATUS "python: the evade package is not built (EVADE_SANITIZE or no EVADE_BUILD_TRAIN)")
  return()
endif()

# Debian's interpreter, which sees Debian's numpy, pytest and torch (a pyenv or venv python3
# earlier on PATH would not). Override with -DPython_EXECUTABLE=...
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the evade package is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
option(EVADE_BUILD_PYTHON "Build the Python package evade (needs pybind11-dev, python3-dev)"
       ${pybind11_FOUND})
if(NOT EVADE_BUILD_PYTHON)
  message(STATUS "python: EVADE_BUILD_PYTHON is OFF (pybind11 found: ${pybind11_FOUND})")
  return()
endif()
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "EVADE_BUILD_PYTHON=ON but pybind11 / Python development files not found "
                      "(scripts/setup.sh installs pybind11-dev and python3-dev)")
endif()

# The extension links the static host libraries into a shared object, so they (and every static
# library they pull in) are compiled position-independent. -fno-semantic-interposition keeps
# GCC's inlining within a file as it is under the default -fPIE.
function(evade_python_make_pic target)
  get_target_property(aliased ${target} ALIASED_TARGET)
  if(aliased)
    set(target ${aliased})
  endif()
  get_property(seen GLOBAL PROPERTY EVADE_PYTHON_PIC_SEEN)
  if(NOT TARGET ${target} OR target IN_LIST seen)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY EVADE_PYTHON_PIC_SEEN ${target})
  get_target_property(imported ${target} IMPORTED)
  if(imported)
    return()
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -fno-semantic-interposition)
    endif()
    get_target_property(deps ${target} LINK_LIBRARIES)
  else()
    set(deps "")
  endif()
  get_target_property(interface_deps ${target} INTERFACE_LINK_LIBRARIES)
  foreach(dep IN LISTS deps interface_deps)
    if(dep AND NOT dep MATCHES "^\\$<" AND TARGET ${dep})
      evade_python_make_pic(${dep})
    endif()
  endforeach()
endfunction()
evade_python_make_pic(evade_train)

set(EVADE_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/evade)
pybind11_add_module(_evade MODULE NO_EXTRAS
  src/module.cpp
  src/array_conversion.cpp
  src/env_options.cpp
  src/json_value.cpp
  src/reach_env_binding.cpp
  src/vec_env_binding.cpp
  src/policy_binding.cpp
  src/python_controller.cpp
  src/evaluate_binding.cpp
  src/tools_binding.cpp
  src/actor_file_binding.cpp
)
target_include_directories(_evade PRIVATE src)
target_link_libraries(_evade PRIVATE evade::train evade_build_info)
set_target_properties(_evade PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${EVADE_PYTHON_PACKAGE_DIR})
evade_warnings(_evade)

# Every .py under evade/ (the sweep subpackage and any other included) is copied beside the
# extension, so the build tree's python/ is the package root.
file(GLOB_RECURSE evade_python_sources CONFIGURE_DEPENDS
     RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/evade/*.py)
set(evade_python_copies "")
foreach(file IN LISTS evade_python_sources)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file}
            ${CMAKE_CURRENT_BINARY_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    VERBATIM)
  list(APPEND evade_python_copies ${CMAKE_CURRENT_BINARY_DIR}/${file})
endforeach()
add_custom_target(evade_python_files ALL DEPENDS ${evade_python_copies})
add_dependencies(_evade evade_python_files)

# Install: the interpreter's site-packages under the install prefix (Debian: the default prefix
# /usr/local gives /usr/local/lib/python3.X/dist-packages, on /usr/bin/python3's sys.path).
set(EVADE_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the evade package, relative to the prefix")
install(TARGETS _evade LIBRARY DESTINATION ${EVADE_PYTHON_INSTALL_DIR}/evade)
install(DIRECTORY evade/ DESTINATION ${EVADE_PYTHON_INSTALL_DIR}/evade
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)

if(EVADE_BUILD_TESTS)
  include(${PROJECT_SOURCE_DIR}/tests/python_tests.cmake)
endif()
