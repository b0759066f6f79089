# Google Benchmark micro-benchmarks of the kernels (Debian's libbenchmark-dev), beside
# `subdiv bench`; built when the library is there.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "libbenchmark-dev not found: no subdiv_microbench")
  return()
endif()
add_executable(subdiv_microbench kernels.cpp)
target_link_libraries(subdiv_microbench PRIVATE engine benchmark::benchmark subdiv_warnings)
if(SUBDIV_BUILD_TESTS)
  # A smoke test (one short run of two cases under the validation layer; no timing checked).
  add_test(NAME microbench_smoke
           COMMAND subdiv_microbench --benchmark_filter=BM_Mask/degree:3/levels:1|BM_Sierpinski/levels:11
                   --benchmark_min_time=0.01)
  set_tests_properties(microbench_smoke PROPERTIES ENVIRONMENT SUBDIV_VALIDATION=1 LABELS microbench)
endif()
