# Host side: MuJoCo benchmark environment, learners, fitting, and the `evade` command line.
find_package(mujoco REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

add_library(evade_train STATIC
  src/mjcf.cpp
  src/sim_model.cpp
  src/sim_state.cpp
  src/obstacle_motion.cpp
  src/perturbation.cpp
  src/task_sampler.cpp
  src/reach_env.cpp
  src/thread_pool.cpp
  src/evaluator.cpp
  src/scripted_controller.cpp
  src/controller_factory.cpp
  src/vec_env.cpp
  src/sac/train_config.cpp
  src/sac/sac_checkpoint.cpp
  src/sac/trainer.cpp
)
add_library(evade::train ALIAS evade_train)
target_include_directories(evade_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(evade_train PUBLIC evade::runtime evade::model_file mujoco::mujoco Eigen3::Eigen
                                          nlohmann_json::nlohmann_json)
# The exported model records the commit it was trained from.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE EVADE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set_source_files_properties(src/sac/trainer.cpp PROPERTIES COMPILE_DEFINITIONS EVADE_GIT_COMMIT="${EVADE_GIT_COMMIT}")
evade_warnings(evade_train)

add_executable(evade
  cli/main.cpp
  cli/cmd_fk.cpp
  cli/cmd_mjcf.cpp
  cli/parse.cpp
  cli/cmd_eval.cpp
  cli/output_file.cpp
  cli/cmd_train.cpp
)
target_include_directories(evade PRIVATE cli)
target_link_libraries(evade PRIVATE evade::train CLI11::CLI11)
evade_warnings(evade)
