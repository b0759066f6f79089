file(GLOB_RECURSE engine_sources CONFIGURE_DEPENDS src/*.cpp)
add_library(engine STATIC ${engine_sources} $<TARGET_OBJECTS:subdiv_volk>
            $<TARGET_OBJECTS:subdiv_shaders>)
add_library(subdiv::engine ALIAS engine)
set_target_properties(engine PROPERTIES OUTPUT_NAME subdiv POSITION_INDEPENDENT_CODE ON
                      EXPORT_NAME engine)
target_include_directories(engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(engine PRIVATE src ${PROJECT_SOURCE_DIR}/shaders)
# The public headers are C++20: a project that links subdiv::engine gets it without asking.
target_compile_features(engine PUBLIC cxx_std_20)
target_compile_definitions(engine PRIVATE SUBDIV_VERSION="${PROJECT_VERSION}")
target_link_libraries(engine
  PRIVATE $<BUILD_INTERFACE:subdiv_volk> $<BUILD_INTERFACE:glm::glm>
          $<BUILD_INTERFACE:subdiv_warnings>
  PUBLIC Threads::Threads ${CMAKE_DL_LIBS})
install(TARGETS engine EXPORT subdivTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/subdiv DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
