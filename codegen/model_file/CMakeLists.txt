# evade::model_file: the policy model file (policy.safetensors) reader, writer and validator.
# Used by the trainer (writes), the code generator and the evade-model tool (read). It depends
# only on the header-only runtime, nlohmann-json and libcrypto (SHA-256), so codegen stays light.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(CLI11 REQUIRED)

set(EVADE_MODEL_FILE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bounded_json.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/content_hash.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/dtype.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/file_io.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/model_file_error.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/policy_model.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/quantize_policy.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/random_policy.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/safetensors.cpp
)

add_library(evade_model_file STATIC ${EVADE_MODEL_FILE_SOURCES})
add_library(evade::model_file ALIAS evade_model_file)
target_include_directories(evade_model_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(evade_model_file PUBLIC evade::runtime
                                       PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto)
evade_warnings(evade_model_file)

# evade-model: make placeholder models, inspect and quantize model files.
add_executable(evade-model tool_main.cpp)
target_link_libraries(evade-model PRIVATE evade::model_file CLI11::CLI11)
evade_warnings(evade-model)

# libFuzzer target (clang only). The library sources are compiled into the fuzzer itself so
# they carry the coverage and sanitizer instrumentation. Driven by scripts/fuzz_model_file.sh.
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
    set(EVADE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer)
    add_executable(fuzz_model_file fuzz_model_file.cpp ${EVADE_MODEL_FILE_SOURCES})
    target_include_directories(fuzz_model_file PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                       ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(fuzz_model_file PRIVATE evade::runtime nlohmann_json::nlohmann_json
                                                  OpenSSL::Crypto)
    target_compile_options(fuzz_model_file PRIVATE ${EVADE_FUZZ_FLAGS})
    target_link_options(fuzz_model_file PRIVATE ${EVADE_FUZZ_FLAGS})
    evade_warnings(fuzz_model_file)
  else()
    message(STATUS "evade: clang without libFuzzer runtime; fuzz_model_file not built")
  endif()
endif()
