# SUBDIV_SANITIZE: everything built with AddressSanitizer and UndefinedBehaviorSanitizer, and
# every report fatal (-fno-sanitize-recover), so that a test that meets undefined behaviour
# fails instead of printing a line and passing. Clang's "undefined" group includes
# float-cast-overflow, which GCC's leaves out (docs/testing.md).
# SUBDIV_FUZZ: the libFuzzer harnesses of tests/fuzz, with the same sanitizers; every source
# also gets coverage instrumentation (-fsanitize=fuzzer-no-link) so that the fuzzers can steer
# by the engine's code as well as the host's. Needs Clang.
option(SUBDIV_SANITIZE "Build with ASan + UBSan, every report fatal" OFF)
option(SUBDIV_FUZZ "Build the libFuzzer harnesses (tests/fuzz; needs Clang)" OFF)

if(SUBDIV_SANITIZE OR SUBDIV_FUZZ)
  set(subdiv_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
  add_compile_options(${subdiv_sanitizers})
  add_link_options(-fsanitize=address,undefined)
endif()

if(SUBDIV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SUBDIV_FUZZ needs Clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
