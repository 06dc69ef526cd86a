# tests/: GoogleTest suites mirroring the source tree, plus a consumer of the installed package.
find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Multiprecision: exact references for the predicates
include(GoogleTest)

# bitemesh_test(<name> <source>...): one test executable, its cases registered with CTest.
function(bitemesh_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE bitemesh::bitemesh GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  bitemesh_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

bitemesh_test(core_metric_test core/metric_test.cpp)
bitemesh_test(core_metric_distance_test core/metric_distance_test.cpp)
bitemesh_test(core_error_test core/error_test.cpp)
bitemesh_test(core_predicates_test core/predicates_test.cpp)
bitemesh_test(core_domain_test core/domain_test.cpp)
bitemesh_test(core_poly_io_test core/poly_io_test.cpp)
bitemesh_test(core_metric_field_test core/metric_field_test.cpp)
bitemesh_test(core_medit_io_test core/medit_io_test.cpp)
bitemesh_test(core_background_field_test core/background_field_test.cpp)
bitemesh_test(core_lfs_test core/lfs_test.cpp)
bitemesh_test(core_control_spacing_test core/control_spacing_test.cpp)
bitemesh_test(core_hessian_field_test core/hessian_field_test.cpp)
bitemesh_test(index_box_tree_test index/box_tree_test.cpp)
target_link_libraries(core_predicates_test PRIVATE Boost::headers)

# The command line's main job and its errors, end to end.
if(BITEMESH_BUILD_TOOLS)
  add_test(NAME cli_demo_runs COMMAND bitemesh_cli demo)
  set_tests_properties(cli_demo_runs PROPERTIES
    PASS_REGULAR_EXPRESSION "M1 \\(\\+\\) M2")
  add_test(NAME cli_demo_bad_metric COMMAND bitemesh_cli demo --m1 1,-2,0)
  set_tests_properties(cli_demo_bad_metric PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli_demo_bad_metric_message COMMAND bitemesh_cli demo --m1 1,-2,0)
  set_tests_properties(cli_demo_bad_metric_message PROPERTIES
    PASS_REGULAR_EXPRESSION "radii must be finite and positive")
  add_test(NAME cli_unknown_command COMMAND bitemesh_cli frobnicate)
  set_tests_properties(cli_unknown_command PROPERTIES WILL_FAIL TRUE)
endif()

# find_package(bitemesh) from a separate project against an install tree. Sanitized builds skip it:
# their static library needs the sanitizer runtime that a plain consumer does not link.
option(BITEMESH_TEST_PACKAGE "Test the installed CMake package with a consumer project" ON)
if(BITEMESH_TEST_PACKAGE AND NOT BITEMESH_SANITIZE)
  add_test(NAME package_consumer
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
      -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(package_consumer PROPERTIES TIMEOUT 300)
endif()
