# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.25)
project(bitemesh
  VERSION 0.1.0
  DESCRIPTION "Anisotropic triangle meshes by ellipse biting"
  LANGUAGES CXX C)

# Options that only make sense when bitemesh is the top-level project default ON there and OFF
# when it is embedded with add_subdirectory, so that consumers do not build our tests.
option(BITEMESH_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(BITEMESH_BUILD_BENCH "Build the Google Benchmark suites" ${PROJECT_IS_TOP_LEVEL})
option(BITEMESH_BUILD_TOOLS "Build the bitemesh command line" ${PROJECT_IS_TOP_LEVEL})
option(BITEMESH_WERROR "Treat warnings on bitemesh's own targets as errors (CI)" OFF)
option(BITEMESH_SCALABLE_MALLOC
  "Link oneTBB's scalable allocator (tbbmalloc_proxy) into the command line and the parallel benchmark (off: it costs 60 % more peak memory for no measured speed; docs/memory.md)" OFF)
option(BITEMESH_MPI "Build the MPI driver (bitemesh::parallel_mpi and bitemesh-mpi) when CMake finds MPI" ON)
option(BITEMESH_PYTHON "Build the Python module (python/) when pybind11 and NumPy are found" ON)
option(BITEMESH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments every target)" OFF)
set(BITEMESH_SANITIZE "" CACHE STRING
  "Comma-separated sanitizers for every target of this build, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(BitemeshWarnings)

if(BITEMESH_SANITIZE)
  # A whole-build choice made by whoever configures this tree; never exported to consumers.
  add_compile_options(-fsanitize=${BITEMESH_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${BITEMESH_SANITIZE})
endif()

if(BITEMESH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BITEMESH_FUZZ needs clang (libFuzzer): configure with CXX=clang++ CC=clang")
  endif()
  # Coverage feedback from the library as well as from the targets.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(index)
add_subdirectory(core)
add_subdirectory(parallel)
add_subdirectory(capi)

# The umbrella target that consumers link: bitemesh::bitemesh (the sequential core, the indexes,
# the parallel layer on oneTBB and the C API).
add_library(bitemesh INTERFACE)
add_library(bitemesh::bitemesh ALIAS bitemesh)
target_link_libraries(bitemesh INTERFACE bitemesh_core bitemesh_index bitemesh_parallel bitemesh_capi)

if(BITEMESH_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
# (Not under the sanitizers: an instrumented extension needs their runtime preloaded into Python.)
set(BITEMESH_PYTHON_BUILT OFF)
if(BITEMESH_PYTHON AND NOT BITEMESH_SANITIZE AND NOT BITEMESH_FUZZ)
  add_subdirectory(python)
endif()
if(BITEMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BITEMESH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(BitemeshPackage)
