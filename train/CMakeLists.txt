# Host side: MuJoCo benchmark environment, learners, fitting, and the `evade` command line.
find_package(mujoco REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)  # Eigen parallelises its GEMMs with it (TrainConfig::gemm_threads)
find_package(Ceres REQUIRED)

add_library(evade_train STATIC
  # sim/: the benchmark simulation (MuJoCo scene, obstacle paths, episodes, vectorised stepping)
  sim/mjcf.cpp
  sim/sim_model.cpp
  sim/sim_state.cpp
  sim/obstacle_motion.cpp
  sim/perturbation.cpp
  sim/task_sampler.cpp
  sim/perception.cpp
  sim/reach_env.cpp
  sim/vec_env.cpp
  # common/: host utilities (thread pool)
  common/thread_pool.cpp
  # controllers/: everything `evade eval --controller KIND` can run
  controllers/scripted_controller.cpp
  controllers/controller_factory.cpp
  controllers/policy_controller.cpp
  controllers/apf_controller.cpp
  controllers/apf_supervised_controller.cpp
  controllers/filter_controller.cpp
  controllers/oracle_controller.cpp
  controllers/obstacle_forecast.cpp
  # apf/: APF parameter files and the Ceres fit
  apf/apf_params_file.cpp
  apf/apf_rollout.cpp
  apf/apf_fit.cpp
  # eval/: the evaluation protocol
  eval/evaluator.cpp
  eval/eval_json.cpp
  eval/fault_injection.cpp
  # sac/: the Soft Actor-Critic trainer
  sac/train_config.cpp
  sac/sac_checkpoint.cpp
  sac/trainer.cpp
  sac/training_filter.cpp
  sac/bf16_matmul.cpp
)
add_library(evade::train ALIAS evade_train)
# Headers sit beside their sources, included by concern: "sim/reach_env.hpp", "sac/trainer.hpp".
target_include_directories(evade_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(evade_train PUBLIC evade::runtime evade::model_file evade::codegen mujoco::mujoco Eigen3::Eigen
                                          nlohmann_json::nlohmann_json)
target_link_libraries(evade_train PRIVATE Ceres::ceres)  # APF fit (apf/apf_fit.cpp) only
# The update's bf16 products (sac/bf16_matmul.cpp, update_precision "bf16"/"auto") on Debian's
# oneDNN (libdnnl-dev, scripts/setup.sh installs it); without it the trainer is fp32 only.
find_library(EVADE_DNNL_LIBRARY dnnl)
find_path(EVADE_DNNL_INCLUDE oneapi/dnnl/dnnl.hpp)
if(EVADE_DNNL_LIBRARY AND EVADE_DNNL_INCLUDE)
  set_source_files_properties(sac/bf16_matmul.cpp PROPERTIES COMPILE_DEFINITIONS EVADE_HAVE_DNNL)
  target_include_directories(evade_train SYSTEM PRIVATE ${EVADE_DNNL_INCLUDE})
  target_link_libraries(evade_train PRIVATE ${EVADE_DNNL_LIBRARY} OpenMP::OpenMP_CXX)
else()
  message(STATUS "train: no oneDNN (libdnnl-dev): update_precision bf16 unavailable")
endif()
# The exported model records the commit it was trained from: a header re-stamped at every build
# (rewritten only when the commit changes), so it cannot go stale between configure runs.
# Link evade_build_info to include "evade/build_info.hpp".
set(EVADE_BUILD_INFO_HEADER ${CMAKE_BINARY_DIR}/generated/build_info/evade/build_info.hpp
    CACHE INTERNAL "written by cmake/write_build_info.cmake")
add_custom_target(evade_build_info_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DHEADER=${EVADE_BUILD_INFO_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/write_build_info.cmake
  BYPRODUCTS ${EVADE_BUILD_INFO_HEADER}
  COMMENT "Stamping the source commit into build_info.hpp")
add_library(evade_build_info INTERFACE)
target_include_directories(evade_build_info INTERFACE ${CMAKE_BINARY_DIR}/generated/build_info)
add_dependencies(evade_build_info evade_build_info_stamp)
target_link_libraries(evade_train PRIVATE evade_build_info)
evade_warnings(evade_train)
# The learner's GEMMs are most of the training time: let Eigen use this CPU's vector units.
# Runtime code stays bit-exact regardless (evade::runtime adds -ffp-contract=off).
if(EVADE_HOST_NATIVE)
  target_compile_options(evade_train PUBLIC -march=native)
  # GCC 12 false positive inside its own avx512fintrin.h when Eigen uses AVX-512 (GCC bug 105593).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(evade_train PUBLIC -Wno-maybe-uninitialized)
  endif()
endif()

add_executable(evade
  cli/main.cpp
  cli/cmd_fk.cpp
  cli/cmd_mjcf.cpp
  cli/parse.cpp
  cli/cmd_eval.cpp
  cli/cmd_stress.cpp
  cli/output_file.cpp
  cli/cmd_train.cpp
  cli/cmd_fit_apf.cpp
)
target_include_directories(evade PRIVATE cli)
target_link_libraries(evade PRIVATE evade::train evade_build_info CLI11::CLI11)
target_compile_definitions(evade PRIVATE EVADE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
evade_warnings(evade)
