# A program that uses subdiv as an installed package:
#   cmake -S examples/api -B build-api -DCMAKE_PREFIX_PATH=/path/to/install && cmake --build build-api
cmake_minimum_required(VERSION 3.25)
project(subdiv_api_example LANGUAGES CXX)
find_package(subdiv REQUIRED)
add_executable(refine_chaikin refine_chaikin.cpp)
target_link_libraries(refine_chaikin PRIVATE subdiv::engine)
