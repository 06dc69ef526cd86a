# SPDX-License-Identifier: BSD-3-Clause
# bench/: Google Benchmark suites. Run with --benchmark_format=json for a comparable record.
find_package(benchmark REQUIRED)
# Found here, not only in index/: imported targets are visible in the directory that finds them
# (a configure without CGAL, whose find_package brought Boost in by accident, failed here).
find_package(Boost 1.74 REQUIRED)

# The revision and build type go into the JSON context of every run (AddCustomContext). The
# revision is taken at build time (a configure-time value went stale with every commit).
set(BITEMESH_REVISION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/bitemesh_revision.h)
add_custom_target(bitemesh_bench_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${BITEMESH_REVISION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/revision.cmake
  BYPRODUCTS ${BITEMESH_REVISION_HEADER}
  COMMENT "bench: git revision")

function(bitemesh_bench name)
  add_executable(${name} ${ARGN} bench_main.cpp)
  target_link_libraries(${name} PRIVATE bitemesh::bitemesh benchmark::benchmark)
  add_dependencies(${name} bitemesh_bench_revision)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_definitions(${name} PRIVATE BITEMESH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
  bitemesh_warnings(${name})
endfunction()

bitemesh_bench(bench_metric metric_bench.cpp)
bitemesh_bench(bench_predicates predicates_bench.cpp)
bitemesh_bench(bench_inputs inputs_bench.cpp)
bitemesh_bench(bench_triangulation triangulation_bench.cpp)
bitemesh_bench(bench_biting biting_bench.cpp)
bitemesh_bench(bench_io io_bench.cpp)
bitemesh_bench(bench_parallel parallel_bench.cpp)
bitemesh_scalable_malloc(bench_parallel)  # as the command line runs
# The R-tree replay compares Boost.Geometry parameters directly (index/ hides them from core).
target_link_libraries(bench_biting PRIVATE Boost::headers)
target_compile_definitions(bench_biting PRIVATE BOOST_ALLOW_DEPRECATED_HEADERS)

# Optional: CGAL's Delaunay on the same points, when libcgal-dev is installed. Not one of our
# targets for warnings: CGAL's templates are not held to our flags.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(bench_cgal_delaunay cgal_delaunay_bench.cpp bench_main.cpp)
  target_link_libraries(bench_cgal_delaunay PRIVATE CGAL::CGAL benchmark::benchmark)
  add_dependencies(bench_cgal_delaunay bitemesh_bench_revision)
  target_include_directories(bench_cgal_delaunay PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_definitions(bench_cgal_delaunay PRIVATE BITEMESH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
  message(STATUS "CGAL ${CGAL_VERSION} found: building bench_cgal_delaunay")
endif()
