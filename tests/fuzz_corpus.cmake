# The libFuzzer targets' committed corpora (tests/fuzz_corpus/TARGET/), replayed in every build by
# a plain driver (tests/fuzz_replay_main.cpp) instead of libFuzzer: g++ builds and the sanitizer
# build run the same inputs. Growing the corpora with libFuzzer: docs/fuzzing.md.
set(EVADE_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus)

add_executable(fuzz_model_file_replay ${PROJECT_SOURCE_DIR}/codegen/model_file/fuzz_model_file.cpp
                                      fuzz_replay_main.cpp)
target_link_libraries(fuzz_model_file_replay PRIVATE evade::model_file)
evade_warnings(fuzz_model_file_replay)
add_test(NAME fuzz_corpus_model_file
  COMMAND fuzz_model_file_replay ${EVADE_FUZZ_CORPUS}/model_file)

# The generator path also reads the model file corpus: every parser refusal must stay a refusal.
add_executable(fuzz_codegen_replay ${PROJECT_SOURCE_DIR}/codegen/fuzz_codegen.cpp
                                   fuzz_replay_main.cpp)
target_link_libraries(fuzz_codegen_replay PRIVATE evade::codegen)
evade_warnings(fuzz_codegen_replay)
add_test(NAME fuzz_corpus_codegen
  COMMAND fuzz_codegen_replay ${EVADE_FUZZ_CORPUS}/codegen ${EVADE_FUZZ_CORPUS}/model_file)
