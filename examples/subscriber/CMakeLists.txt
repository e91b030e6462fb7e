# A standalone application that subscribes to a vtpipe topic: find_package(vtpipe), link
# vtp::dds (the subscriber API) and vtp::schemas (the generated protobuf messages).
cmake_minimum_required(VERSION 3.25)
project(vtp_subscriber_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vtpipe REQUIRED)
add_executable(contact_subscriber main.cpp)
target_link_libraries(contact_subscriber PRIVATE vtp::dds vtp::schemas)
