# volk from Debian's libvulkan-volk-dev, which installs only volk.h and volk.c: build the
# loader shim as an object library (linked into the engine) with VK_NO_PROTOTYPES.
# find_package(volk) is not used: it finds GNU Radio's unrelated VOLK.
find_path(VOLK_INCLUDE_DIR volk.h volk.c REQUIRED)
add_library(subdiv_volk OBJECT ${VOLK_INCLUDE_DIR}/volk.c)
target_include_directories(subdiv_volk PUBLIC $<BUILD_INTERFACE:${VOLK_INCLUDE_DIR}>)
target_compile_definitions(subdiv_volk PUBLIC VK_NO_PROTOTYPES)
target_link_libraries(subdiv_volk PUBLIC $<BUILD_INTERFACE:Vulkan::Headers>)
set_target_properties(subdiv_volk PROPERTIES POSITION_INDEPENDENT_CODE ON)
