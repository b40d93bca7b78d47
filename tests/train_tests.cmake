evade_add_test(test_sim
  SOURCES test_sim.cpp test_cli.cpp
  LIBS evade::train)
add_dependencies(test_sim evade)
evade_add_test(test_env
  SOURCES test_env.cpp
  LIBS evade::train)
evade_add_test(test_sac
  SOURCES test_sac.cpp
  LIBS evade::train)
evade_add_test(test_sac_training
  SOURCES test_sac_training.cpp
  LIBS evade::train)
