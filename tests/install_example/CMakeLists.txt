# The README's library example as a project of its own (run.cmake writes main.cpp beside this file
# from the README's text): it finds the installed qlod package.
cmake_minimum_required(VERSION 3.25)
project(lod_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(qlod REQUIRED)
add_executable(lod_example main.cpp)
target_link_libraries(lod_example PRIVATE qlod::qlod)
