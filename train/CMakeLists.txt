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
)
add_library(evade::train ALIAS evade_train)
target_include_directories(evade_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(evade_train PUBLIC evade::runtime mujoco::mujoco Eigen3::Eigen nlohmann_json::nlohmann_json)
evade_warnings(evade_train)

add_executable(evade
  cli/main.cpp
  cli/cmd_fk.cpp
  cli/cmd_mjcf.cpp
  cli/parse.cpp
  cli/cmd_eval.cpp
  cli/output_file.cpp
)
target_include_directories(evade PRIVATE cli)
target_link_libraries(evade PRIVATE evade::train CLI11::CLI11)
evade_warnings(evade)
