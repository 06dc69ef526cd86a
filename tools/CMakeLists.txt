# tools/: the bitemesh command line. Thin: parse options, call the library, print or write.
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

add_executable(bitemesh_cli bitemesh.cpp)
set_target_properties(bitemesh_cli PROPERTIES OUTPUT_NAME bitemesh)
target_link_libraries(bitemesh_cli PRIVATE bitemesh::bitemesh Boost::program_options)
target_compile_definitions(bitemesh_cli PRIVATE
  BITEMESH_VERSION="${PROJECT_VERSION}"
  BITEMESH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  BITEMESH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  BITEMESH_SANITIZE_FLAGS="${BITEMESH_SANITIZE}")
bitemesh_warnings(bitemesh_cli)
bitemesh_scalable_malloc(bitemesh_cli)
install(TARGETS bitemesh_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
