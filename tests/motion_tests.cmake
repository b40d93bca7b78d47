evade_add_test(test_motion
  SOURCES test_obstacle_motion.cpp test_task_sampler.cpp
  LIBS evade::train)
