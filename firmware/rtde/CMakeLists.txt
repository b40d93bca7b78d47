# firmware/rtde/: Universal Robots RTDE protocol 2 (docs/ur_rtde.md) and the perception packet.
#   evade_rtde              big-endian codec, packages, package stream, client, server, UDP packet
#   fuzz_rtde_package       libFuzzer targets (clang only), driven by scripts/fuzz_rtde.sh
#   fuzz_perception_packet
# Host-only (POSIX sockets); no MuJoCo, so the fuzz build (EVADE_BUILD_TRAIN=OFF) has it.
set(EVADE_RTDE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/rtde_package.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/perception_packet.cpp)
add_library(evade_rtde STATIC ${EVADE_RTDE_SOURCES} src/socket.cpp src/rtde_client.cpp
                              src/rtde_server.cpp)
add_library(evade::rtde ALIAS evade_rtde)
target_include_directories(evade_rtde PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
evade_warnings(evade_rtde)

if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
  check_cxx_source_compiles(
    "#include <cstddef>
     #include <cstdint>
     extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }"
    EVADE_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  if(EVADE_HAVE_LIBFUZZER)
    # The parsers are compiled into each fuzzer so they carry its instrumentation.
    set(EVADE_RTDE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                              -fno-omit-frame-pointer)
    foreach(target fuzz_rtde_package fuzz_perception_packet)
      add_executable(${target} ${target}.cpp ${EVADE_RTDE_SOURCES})
      target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
      target_compile_options(${target} PRIVATE ${EVADE_RTDE_FUZZ_FLAGS})
      target_link_options(${target} PRIVATE ${EVADE_RTDE_FUZZ_FLAGS})
      evade_warnings(${target})
    endforeach()
  endif()
endif()
