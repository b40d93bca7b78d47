# The code generator (included from codegen/CMakeLists.txt).
# evade::codegen: generator library (model -> sources, golden vectors, the reference policy prepared
# for evaluation, the safety filter's parameter files); evade-codegen: the command line. Links
# evade::model_file, nlohmann_json and CLI11 only: no MuJoCo, Ceres or Eigen.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(EVADE_CODEGEN_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/emit_sources.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/generate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/golden.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/hexfloat.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/identifier.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/output_files.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/prepared_policy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/quoting.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/safety_filter_params.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/ranged_param.cpp
)

add_library(evade_codegen STATIC ${EVADE_CODEGEN_SOURCES})
add_library(evade::codegen ALIAS evade_codegen)
target_include_directories(evade_codegen PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(evade_codegen PUBLIC evade::model_file evade::runtime
                                            nlohmann_json::nlohmann_json)
evade_warnings(evade_codegen)

add_executable(evade-codegen ${CMAKE_CURRENT_LIST_DIR}/tool/main.cpp)
add_executable(evade::evade-codegen ALIAS evade-codegen)
target_link_libraries(evade-codegen PRIVATE evade::codegen CLI11::CLI11)
evade_warnings(evade-codegen)

# libFuzzer target for the generator path (clang only), driven by scripts/fuzz_codegen.sh. As
# fuzz_model_file, it compiles the library sources itself so they carry the instrumentation.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND EVADE_HAVE_LIBFUZZER)
  set(EVADE_CODEGEN_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                               -fno-omit-frame-pointer)
  get_target_property(evade_model_file_sources evade_model_file SOURCES)  # absolute paths
  add_executable(fuzz_codegen ${CMAKE_CURRENT_LIST_DIR}/fuzz_codegen.cpp ${EVADE_CODEGEN_SOURCES}
                              ${evade_model_file_sources})
  target_include_directories(fuzz_codegen PRIVATE ${CMAKE_CURRENT_LIST_DIR}/include
                                                  ${CMAKE_CURRENT_LIST_DIR}/model_file/include
                                                  ${CMAKE_CURRENT_LIST_DIR}/model_file/src)
  find_package(OpenSSL REQUIRED COMPONENTS Crypto)
  target_link_libraries(fuzz_codegen PRIVATE evade::runtime nlohmann_json::nlohmann_json
                                             OpenSSL::Crypto)
  target_compile_options(fuzz_codegen PRIVATE ${EVADE_CODEGEN_FUZZ_FLAGS})
  target_link_options(fuzz_codegen PRIVATE ${EVADE_CODEGEN_FUZZ_FLAGS})
  evade_warnings(fuzz_codegen)
endif()
