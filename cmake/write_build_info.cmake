# Script mode (cmake -P), run at every build by the evade_build_info_stamp target
# (train/CMakeLists.txt): writes HEADER with the commit of the source tree, so that an exported
# model records the commit its trainer was built from, not the one CMake was configured at.
#   -DSOURCE_DIR=<repo> -DHEADER=<out.hpp>             write HEADER (only if its text changes, so
#                                                      nothing recompiles on an unchanged tree)
#   -DSOURCE_DIR=<repo> -DHEADER=<out.hpp> -DCHECK=ON  fail if HEADER names another commit (CTest
#                                                      build_info_is_current)
# The stamp is `git rev-parse --short=12 HEAD`, plus "-dirty" when tracked files differ from HEAD;
# empty outside a git checkout.
foreach(var SOURCE_DIR HEADER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "write_build_info.cmake: -D${var}=... is required")
  endif()
endforeach()

find_package(Git QUIET)
set(commit "")
set(dirty "")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    set(commit "")
  else()
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE changes ERROR_QUIET)
    if(NOT changes STREQUAL "")
      set(dirty "-dirty")
    endif()
  endif()
endif()

if(CHECK)
  # Compares the commit only: "-dirty" flips with every edit, and an edit without a rebuild is
  # not what this test is about (a stamp frozen at configure time is).
  if(NOT EXISTS ${HEADER})
    message(FATAL_ERROR "build info: ${HEADER} does not exist; build the project first")
  endif()
  file(READ ${HEADER} text)
  if(NOT text MATCHES "kGitCommit\\[\\] = \"([0-9a-f]*)(-dirty)?\"")
    message(FATAL_ERROR "build info: ${HEADER} has no kGitCommit line")
  endif()
  if(NOT CMAKE_MATCH_1 STREQUAL commit)
    message(FATAL_ERROR "build info: ${HEADER} says commit '${CMAKE_MATCH_1}' but the source tree "
                        "${SOURCE_DIR} is at '${commit}'")
  endif()
  message(STATUS "build info: commit '${commit}' matches the source tree")
  return()
endif()

set(text "// Generated at build time by cmake/write_build_info.cmake; do not edit.
#pragma once

namespace evade::build_info {
// The source tree's commit when this build ran (\"\" outside a git checkout; \"-dirty\" appended
// when tracked files differed from it).
inline constexpr char kGitCommit[] = \"${commit}${dirty}\";
}  // namespace evade::build_info
")
file(WRITE ${HEADER}.tmp "${text}")
file(COPY_FILE ${HEADER}.tmp ${HEADER} ONLY_IF_DIFFERENT)
file(REMOVE ${HEADER}.tmp)
