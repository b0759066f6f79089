file(GLOB host_sources CONFIGURE_DEPENDS *.cpp)
list(FILTER host_sources EXCLUDE REGEX ".*/main\\.cpp$")
# The CLI's logic (spec parsing, writers, commands) as a library the tests can link too.
add_library(subdiv_host STATIC ${host_sources})
target_include_directories(subdiv_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(subdiv_host PUBLIC engine CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE subdiv_warnings)
target_compile_definitions(subdiv_host PRIVATE SUBDIV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(subdiv main.cpp)
target_link_libraries(subdiv PRIVATE subdiv_host subdiv_warnings)
install(TARGETS subdiv RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/subdiv/examples
        FILES_MATCHING PATTERN "*.json" PATTERN "*.csv")
