evade_add_test(test_sim
  SOURCES test_sim.cpp test_cli.cpp
  LIBS evade::train)
add_dependencies(test_sim evade)
target_link_libraries(test_sim PRIVATE evade_build_info)  # CliVersion
evade_add_test(test_env
  SOURCES test_env.cpp
  LIBS evade::train)
evade_add_test(test_sac
  SOURCES test_sac.cpp
  LIBS evade::train)
evade_add_test(test_sac_training
  SOURCES test_sac_training.cpp
  LIBS evade::train)
# The update's bf16 products (update_precision "bf16", issue 18 item 4).
evade_add_test(test_sac_bf16
  SOURCES test_sac_bf16.cpp
  LIBS evade::train)
# The commit stamp in exported models follows the source tree (re-stamped at build, not configure).
add_test(NAME build_info_is_current
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DHEADER=${EVADE_BUILD_INFO_HEADER}
          -DCHECK=ON -P ${PROJECT_SOURCE_DIR}/cmake/write_build_info.cmake)
# The safety filter in the evaluator: specs, parameter files, exit 2 (issue 14, item 3).
evade_add_test(test_filter_controller
  SOURCES test_filter_controller.cpp
  LIBS evade::train)
add_dependencies(test_filter_controller evade)
# The supervisor without faults equals the raw policy; --faults injection (issue 14, item 4).
evade_add_test(test_faults
  SOURCES test_faults.cpp
  LIBS evade::train)
# The oracle: servo model vs MuJoCo, a policy collision it avoids, determinism, spec errors
# (issue 14, item 2).
evade_add_test(test_oracle
  SOURCES test_oracle.cpp
  LIBS evade::train)
add_dependencies(test_oracle evade)
# The runtime's harmonic forecast and crossing planner (the safety filter's planning mode)
# against the oracle's double forecast they port, and in closed loop.
evade_add_test(test_harmonic_forecast
  SOURCES test_harmonic_forecast.cpp
  LIBS evade::train)
# Perception profiles, measurement stamps and the rich_stamped observation (issue 15).
evade_add_test(test_perception
  SOURCES test_perception.cpp
  LIBS evade::train)
