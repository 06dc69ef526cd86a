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

# bitemesh-mpi: the same command line, meshing through the MPI driver (parallel/mpi.hpp) when run
# under mpirun; rank 0 reports and writes.
if(TARGET bitemesh_parallel_mpi)
  add_executable(bitemesh_mpi bitemesh.cpp)
  set_target_properties(bitemesh_mpi PROPERTIES OUTPUT_NAME bitemesh-mpi)
  target_link_libraries(bitemesh_mpi PRIVATE bitemesh::bitemesh bitemesh::parallel_mpi Boost::program_options)
  target_compile_definitions(bitemesh_mpi PRIVATE
    BITEMESH_MPI_DRIVER=1
    BITEMESH_VERSION="${PROJECT_VERSION}"
    BITEMESH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
    BITEMESH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    BITEMESH_SANITIZE_FLAGS="${BITEMESH_SANITIZE}")
  bitemesh_warnings(bitemesh_mpi)
  install(TARGETS bitemesh_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
