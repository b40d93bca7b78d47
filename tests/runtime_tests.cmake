evade_add_test(test_runtime
  SOURCES test_det_math.cpp test_kinematics.cpp
  LIBS evade::runtime)
