# tools/bench's generators and A* (gapf_bench_core exists only with GAPF_BUILD_BENCHMARKS).
if(TARGET gapf_bench_core)
  gapf_module_tests(bench gapf_bench_core)
endif()
