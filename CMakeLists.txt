cmake_minimum_required(VERSION 3.25)
project(subdiv VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Curve and fractal refinement by subdivision on Vulkan compute")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SUBDIV_WERROR "Treat warnings as errors" OFF)
option(SUBDIV_BUILD_TESTS "Build the test suite" ON)
# SUBDIV_SANITIZE (ASan + UBSan) and SUBDIV_FUZZ (the libFuzzer harnesses): docs/testing.md.

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
include(Volk)           # the static volk target (Debian ships only volk.h / volk.c)
include(EmbedShaders)   # subdiv_embed_shaders()
include(Sanitizers)     # SUBDIV_SANITIZE, SUBDIV_FUZZ

add_library(subdiv_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # -Wno-missing-field-initializers: `VkBufferCreateInfo info{VK_STRUCTURE_TYPE_...}` is the
  # idiomatic Vulkan initialisation; the remaining members are value-initialised on purpose.
  target_compile_options(subdiv_warnings INTERFACE -Wall -Wextra -Wpedantic
                         -Wno-missing-field-initializers $<$<BOOL:${SUBDIV_WERROR}>:-Werror>)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict positives inside std::string::assign at -O2 (GCC bug 105651).
  target_compile_options(subdiv_warnings INTERFACE -Wno-restrict)
endif()

add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(host)

if(SUBDIV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SUBDIV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(bench/micro)

# The CMake package: find_package(subdiv) + target_link_libraries(app subdiv::engine).
include(CMakePackageConfigHelpers)
install(EXPORT subdivTargets NAMESPACE subdiv:: FILE subdivTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/subdiv)
configure_package_config_file(cmake/subdivConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/subdivConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/subdiv)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/subdivConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/subdivConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/subdivConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/subdiv)
