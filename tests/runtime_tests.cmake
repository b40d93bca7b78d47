evade_add_test(test_runtime
  SOURCES test_det_math.cpp test_kinematics.cpp test_splitmix64.cpp test_obstacle_stamp.cpp
  LIBS evade::runtime)
find_package(Ceres QUIET)
if(Ceres_FOUND)
  evade_add_test(test_kinematics_jet
    SOURCES test_kinematics_jet.cpp
    LIBS evade::runtime Ceres::ceres)
else()
  evade_add_skipped_test(test_kinematics_jet "Ceres not found (apt-get install libceres-dev)")
endif()
# The predictive safety filter (issue 14, item 3).
evade_add_test(test_safety_filter
  SOURCES test_safety_filter.cpp test_crossing_planner.cpp
  LIBS evade::runtime)
