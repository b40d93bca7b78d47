# evade-bench: every micro-benchmark of the project, named BM_<What>. Not run in CI.
find_package(benchmark REQUIRED)
add_executable(evade-bench
  bench_kinematics.cpp
  bench_sim.cpp
  bench_env.cpp
)
target_link_libraries(evade-bench PRIVATE evade::train benchmark::benchmark benchmark::benchmark_main)
evade_warnings(evade-bench)
