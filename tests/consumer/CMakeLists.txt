# SPDX-License-Identifier: BSD-3-Clause
# A stand-alone project that uses bitemesh only through its installed CMake package.
cmake_minimum_required(VERSION 3.25)
project(bitemesh_consumer LANGUAGES CXX)
find_package(bitemesh 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE bitemesh::bitemesh)
