# Sources in folders by role (cli, commands, inputs, outputs, bench), included from host/ as
# "inputs/spec.hpp".
file(GLOB_RECURSE host_sources CONFIGURE_DEPENDS *.cpp)
list(FILTER host_sources EXCLUDE REGEX ".*/cli/main\\.cpp$")
# The CLI's logic (spec parsing, writers, commands) as a library the tests can link too.
add_library(subdiv_host STATIC ${host_sources})
target_include_directories(subdiv_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(subdiv_host PUBLIC engine CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE subdiv_warnings)
target_compile_definitions(subdiv_host PRIVATE SUBDIV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# subdiv bench reports the build type and the commit it was built from (commit.hpp, written at
# every build by cmake/WriteCommit.cmake).
set(subdiv_commit_header ${CMAKE_CURRENT_BINARY_DIR}/generated/commit.hpp)
add_custom_target(subdiv_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${subdiv_commit_header}
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteCommit.cmake
  BYPRODUCTS ${subdiv_commit_header}
  COMMENT "Recording the commit for subdiv bench" VERBATIM)
add_dependencies(subdiv_host subdiv_commit)
target_include_directories(subdiv_host PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(subdiv_build_type "${CMAKE_BUILD_TYPE}")
if(subdiv_build_type STREQUAL "")
  set(subdiv_build_type "$<CONFIG>")
endif()
set_source_files_properties(bench/report.cpp PROPERTIES COMPILE_DEFINITIONS
  "SUBDIV_BUILD_TYPE=\"${subdiv_build_type}\"")
add_executable(subdiv cli/main.cpp)
target_link_libraries(subdiv PRIVATE subdiv_host subdiv_warnings)
install(TARGETS subdiv RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/subdiv/examples
        FILES_MATCHING PATTERN "*.json" PATTERN "*.csv" PATTERN "*.cpp" PATTERN "CMakeLists.txt")
