# libFuzzer harnesses (SUBDIV_FUZZ=ON, Clang): fuzz_spec, fuzz_points_file, fuzz_npy, each
# built with -fsanitize=fuzzer,address,undefined. corpus/<name> holds each one's seeds (and the
# inputs of past findings); data/ the files that fuzzed specs may name. `setup.sh test` under
# CI=true fuzzes each for a bounded time (docs/testing.md).
foreach(name spec points_file npy)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE subdiv_host subdiv_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE
                             SUBDIV_FUZZ_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(SUBDIV_BUILD_TESTS)
    # Every seed and past finding once, without fuzzing: a quick regression test.
    add_test(NAME fuzz_${name}.corpus
             COMMAND fuzz_${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_${name}.corpus PROPERTIES LABELS fuzz)
  endif()
endforeach()
