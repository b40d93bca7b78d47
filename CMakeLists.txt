cmake_minimum_required(VERSION 3.25)
project(evade VERSION 0.1.0 LANGUAGES CXX)

# evade: a robot-arm controller maker (see README.md). One project, folders follow the pipeline:
# runtime (embedded library) -> train (MuJoCo benchmark, learners, evaluator) -> codegen -> firmware.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(EVADE_BUILD_TRAIN "Build the host side (MuJoCo benchmark, trainers, CLI)" ON)
option(EVADE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(EVADE_BUILD_BENCH "Build the Google Benchmark binary evade-bench" ON)
option(EVADE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(EVADE_HOST_NATIVE "Compile the host side (training, evaluation) for this CPU (-march=native)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(EvadeWarnings)
if(EVADE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

add_subdirectory(runtime)
add_subdirectory(codegen)
include(EvadePolicy)       # evade_add_policy(): generated policy code as a library
add_subdirectory(models)   # the shipped policy, generated and compiled in every build
if(EVADE_BUILD_TRAIN)
  add_subdirectory(train)
endif()
if(EVADE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(firmware)  # after train and tests: it adds the SIL controller to evade_train
add_subdirectory(python)    # the Python package evade (docs/python.md); after firmware: links evade_train
add_subdirectory(firmware/rtde)  # RTDE for UR e-Series: protocol, client, server (docs/ur_rtde.md)
if(EVADE_BUILD_TRAIN)  # evade-ur (firmware on a host, over RTDE) and evade-ursim (MuJoCo robot)
  add_subdirectory(firmware/ur)
  add_subdirectory(train/ursim)
endif()
if(EVADE_BUILD_BENCH AND EVADE_BUILD_TRAIN)
  add_subdirectory(bench)
endif()

include(EvadeInstall)      # cmake --install: runtime headers, evade-codegen, package config
