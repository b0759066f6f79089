find_package(GTest REQUIRED)
include(GoogleTest)
# Tests in folders mirroring the code (engine/, host/inputs/, host/outputs/, cli/, bench/). One
# executable, and one ctest label, per test_<name>.cpp, or per set of test_<name>.<topic>.cpp
# (a suite split by topic); support/test_support.cpp is shared by all.
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER test_sources EXCLUDE REGEX "/tests/(support|fuzz)/")
set(test_names "")
foreach(src IN LISTS test_sources)
  get_filename_component(name ${src} NAME_WE)  # test_cli.options.cpp -> test_cli
  list(APPEND test_names ${name})
  list(APPEND sources_of_${name} ${src})
endforeach()
list(REMOVE_DUPLICATES test_names)
add_library(subdiv_test_support STATIC support/test_support.cpp)
target_include_directories(subdiv_test_support PUBLIC support)
target_link_libraries(subdiv_test_support PUBLIC engine GTest::gtest PRIVATE subdiv_warnings)
target_compile_definitions(subdiv_test_support PUBLIC
  SUBDIV_CLI="$<TARGET_FILE:subdiv>" SUBDIV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SUBDIV_BINARY_DIR="${PROJECT_BINARY_DIR}")
foreach(name IN LISTS test_names)
  add_executable(${name} ${sources_of_${name}})
  target_link_libraries(${name} PRIVATE subdiv_test_support GTest::gtest_main subdiv_warnings)
  if(name MATCHES "^test_(plan|stream_plan)$")  # white-box tests of the engine's planners
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/engine/src
                               ${PROJECT_SOURCE_DIR}/shaders)
  endif()
  if(name MATCHES "cli|spec|host")  # tests of the command-line program and its formats
    target_link_libraries(${name} PRIVATE subdiv_host)
    add_dependencies(${name} subdiv)
  endif()
  if(name STREQUAL "test_cli_help")  # runs cmake/WriteCommit.cmake outside a git checkout
    target_compile_definitions(${name} PRIVATE SUBDIV_CMAKE_COMMAND="${CMAKE_COMMAND}")
  endif()
  set(filter "")
  if(name STREQUAL "test_cli_stream")  # its peak-memory test runs alone, below
    set(filter TEST_FILTER "-StreamedMemory.*")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${filter} PROPERTIES LABELS ${name})
endforeach()

# The peak resident memory of streamed refines, measured on the process itself: an earlier form
# of this test once read 10 MiB more in a parallel ctest run than alone, cause not found. So
# they run with the machine to themselves.
add_test(NAME StreamedMemory.ProcessPeakStaysWithinTheLimit
         COMMAND test_cli_stream --gtest_filter=StreamedMemory.*)
set_tests_properties(StreamedMemory.ProcessPeakStaysWithinTheLimit PROPERTIES
                     RUN_SERIAL TRUE LABELS test_cli_stream)

# The same GPU suites once more with synchronization validation (lavapipe forgives missing
# barriers; the layer does not).
foreach(name test_gpu_mask test_gpu_ifs)
  add_test(NAME ${name}.sync_validation COMMAND ${name})
  set_tests_properties(${name}.sync_validation PROPERTIES ENVIRONMENT SUBDIV_SYNC_VALIDATION=1)
endforeach()

# The IFS and streaming suites once more with every job's levels fused in pairs (on lavapipe
# only large or prepared jobs fuse by default, so the random tests would rarely reach those
# kernels; test_gpu_mask forces mask fusion in tests of its own).
foreach(name test_gpu_ifs test_gpu_stream)
  add_test(NAME ${name}.fused COMMAND ${name})
  set_tests_properties(${name}.fused PROPERTIES ENVIRONMENT
                       "SUBDIV_FUSE_IFS=1;SUBDIV_FUSE_MASKS=1")
endforeach()

# The mask and IFS suites once more with float32 moved as vec4s of four floats, the access
# GPUs get (on CPU devices the kernels move 64-bit words; test_gpu_words compares the two).
foreach(name test_gpu_mask test_gpu_ifs)
  add_test(NAME ${name}.vec4 COMMAND ${name})
  set_tests_properties(${name}.vec4 PROPERTIES ENVIRONMENT SUBDIV_WORDS64=0)
endforeach()

# find_package(subdiv) from an installed tree, building and running the installed examples/api.
add_test(NAME install_consumer COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
         -DBINARY_DIR=${PROJECT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES RUN_SERIAL TRUE)
# The README's library example (its CMakeLists.txt and main.cpp, taken from README.md), built
# against an installed tree with find_package alone, run, and its output compared.
add_test(NAME readme_library COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
         -DBINARY_DIR=${PROJECT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/readme_library.cmake)
set_tests_properties(readme_library PROPERTIES RUN_SERIAL TRUE)

# The CPU reference's clamped levels and limit stencils against scipy (python3-scipy): scipy is
# the field's reference for splines.
add_executable(print_reference_stencils engine/print_reference_stencils.cpp)
target_link_libraries(print_reference_stencils PRIVATE engine subdiv_warnings)
add_test(NAME reference_vs_scipy
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/engine/reference_vs_scipy.py
                 $<TARGET_FILE:print_reference_stencils>)

# Our PLY files read back by meshio (python3-meshio) and assimp (assimp-utils), as users open
# them: curves, Bezier pieces, tetrahedra and an indexed mesh.
add_test(NAME ply_readers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ply_readers.py
         $<TARGET_FILE:subdiv> ${PROJECT_SOURCE_DIR}/examples
         ${PROJECT_BINARY_DIR}/Testing/ply-readers)
set_tests_properties(ply_readers PROPERTIES ENVIRONMENT SUBDIV_VALIDATION=1)
