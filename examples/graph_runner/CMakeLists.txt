# A standalone application built against an installed vtpipe: find_package(vtpipe).
cmake_minimum_required(VERSION 3.25)
project(graph_runner LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vtpipe REQUIRED)
add_executable(graph_runner main.cpp)
target_link_libraries(graph_runner PRIVATE vtp::stages)
