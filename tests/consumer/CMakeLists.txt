# A project outside the evade tree: finds an installed evade, generates a policy from a model
# file at build time with evade_add_policy() and checks it against its golden vectors.
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=<evade prefix> -DMODEL=<model.safetensors>
cmake_minimum_required(VERSION 3.25)
project(evade_consumer LANGUAGES CXX)

find_package(evade 0.1 REQUIRED)
if(NOT MODEL)
  message(FATAL_ERROR "give -DMODEL=<model.safetensors>")
endif()

evade_add_policy(TARGET consumer_policy MODEL "${MODEL}" NAME my_policy)
target_compile_options(consumer_policy PRIVATE -Wall -Wextra -Wpedantic -Werror)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE consumer_policy)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
