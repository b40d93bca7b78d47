# APF controller, its Ceres fit and the safety supervisor (issue 6).
find_package(Ceres REQUIRED)
evade_add_test(test_apf
  SOURCES test_apf.cpp
  LIBS evade::runtime Ceres::ceres)
evade_add_test(test_supervisor
  SOURCES test_supervisor.cpp
  LIBS evade::runtime)
if(EVADE_BUILD_TRAIN)
  evade_add_test(test_apf_fit
    SOURCES test_apf_fit.cpp
    LIBS evade::train)
endif()
