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
                                          evade_shipped_policy_fma)
set_source_files_properties(bench_policy.cpp PROPERTIES COMPILE_DEFINITIONS
                            EVADE_BENCH_POLICY_MODEL="${CMAKE_SOURCE_DIR}/models/policy.safetensors")
evade_warnings(evade-bench)
