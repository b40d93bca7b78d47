# A real SIGKILL of `evade train` and a resume in a fresh process, against an uninterrupted run.
evade_add_test(test_train_kill
  SOURCES test_train_kill.cpp
  LIBS evade::train)
add_dependencies(test_train_kill evade)
# UR's published UR5e parameters as literals vs the runtime tables, FK and `evade mjcf`.
evade_add_test(test_ur5e_datasheet
  SOURCES test_ur5e_datasheet.cpp
  LIBS evade::train)
add_dependencies(test_ur5e_datasheet evade)
