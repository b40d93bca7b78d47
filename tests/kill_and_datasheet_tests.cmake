# A real SIGKILL of `evade train` and a resume in a fresh process, against an uninterrupted run.
evade_add_test(test_train_kill
  SOURCES test_train_kill.cpp
  LIBS evade::train)
add_dependencies(test_train_kill evade)
