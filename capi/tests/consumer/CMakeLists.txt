# A user's project: find the installed gic through its CMake package.
cmake_minimum_required(VERSION 3.16)
project(gic_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(gic 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE gic::gic)
