# evade-bench: every micro-benchmark of the project, named BM_<What>. Not run in CI.
find_package(benchmark REQUIRED)
add_executable(evade-bench
  bench_kinematics.cpp
  bench_sim.cpp
  bench_env.cpp
  bench_sac.cpp
  bench_policy.cpp
  bench_apf.cpp
  bench_safety_filter.cpp
)
target_link_libraries(evade-bench PRIVATE evade::train benchmark::benchmark benchmark::benchmark_main)
# BM_Policy*: the generated shipped policy against Eigen and naive loops on the same weights.
target_link_libraries(evade-bench PRIVATE evade_shipped_policy evade_shipped_policy_filtered
                                          evade_shipped_policy_fma evade_shipped_policy_int8)
set_source_files_properties(bench_policy.cpp PROPERTIES COMPILE_DEFINITIONS
                            EVADE_BENCH_POLICY_MODEL="${CMAKE_SOURCE_DIR}/models/policy.safetensors")
set_source_files_properties(bench_safety_filter.cpp PROPERTIES COMPILE_DEFINITIONS
                            EVADE_BENCH_PLANNING_PARAMS="${CMAKE_SOURCE_DIR}/models/safety_filter_planning.json")
evade_warnings(evade-bench)
# BM_SacUpdateRooflineDnnl (bench_sac_bf16.cpp): the update's products on oneDNN in fp32 and bf16,
# built when Debian's libdnnl-dev is there (scripts/setup.sh installs it).
find_library(EVADE_DNNL_LIBRARY dnnl)
find_path(EVADE_DNNL_INCLUDE oneapi/dnnl/dnnl.hpp)
find_package(OpenMP)
if(EVADE_DNNL_LIBRARY AND EVADE_DNNL_INCLUDE AND OpenMP_CXX_FOUND)
  target_sources(evade-bench PRIVATE bench_sac_bf16.cpp)
  target_include_directories(evade-bench SYSTEM PRIVATE ${EVADE_DNNL_INCLUDE})
  target_link_libraries(evade-bench PRIVATE ${EVADE_DNNL_LIBRARY} OpenMP::OpenMP_CXX)
else()
  message(STATUS "bench: no oneDNN (libdnnl-dev): BM_SacUpdateRooflineDnnl not built")
endif()
