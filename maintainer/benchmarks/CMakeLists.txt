# Benchmarks (Google Benchmark). Run them with maintainer/benchmarks/run_lb_benchmark.sh.
find_package(benchmark REQUIRED)
add_executable(lb_benchmark lb_benchmark.cpp memory_bandwidth.cpp)
target_link_libraries(lb_benchmark PRIVATE cortexflow_core cortexflow_options benchmark::benchmark)
if(BUILD_TESTING)
  # Smoke test: the benchmark builds and runs (tiny sizes); speed is measured by hand, not in CI.
  add_test(NAME benchmark_smoke COMMAND lb_benchmark --quick --json=${CMAKE_CURRENT_BINARY_DIR}/smoke.json)
  set_tests_properties(benchmark_smoke PROPERTIES LABELS benchmark TIMEOUT 300)
endif()
