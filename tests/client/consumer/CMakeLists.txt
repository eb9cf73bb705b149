# A project of a strider user: builds against the installed package alone.
cmake_minimum_required(VERSION 3.25)
project(strider_consumer LANGUAGES CXX)
find_package(strider 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE strider::client)
