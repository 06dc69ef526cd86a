# SPDX-License-Identifier: BSD-3-Clause
# tools/: the bitemesh command line (cli/, one file per command). Thin: parse options, call the
# library, print or write.
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

set(BITEMESH_CLI_SOURCES cli/main.cpp cli/common.cpp cli/report.cpp cli/mesh.cpp cli/quality.cpp cli/spacing.cpp
                         cli/demo.cpp cli/info.cpp cli/merge.cpp)

# bitemesh_command_line(<target> <output name>): the command line over the library.
function(bitemesh_command_line target name)
  add_executable(${target} ${BITEMESH_CLI_SOURCES})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(${target} PRIVATE bitemesh::bitemesh Boost::program_options)
  target_compile_definitions(${target} PRIVATE
    BITEMESH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
    BITEMESH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    BITEMESH_SANITIZE_FLAGS="${BITEMESH_SANITIZE}")
  bitemesh_warnings(${target})
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

bitemesh_command_line(bitemesh_cli bitemesh)
bitemesh_scalable_malloc(bitemesh_cli)

# bitemesh-mpi: the same command line, meshing through the MPI driver (parallel/mpi.hpp) when run
# under mpirun; rank 0 reports and writes.
if(TARGET bitemesh_parallel_mpi)
  bitemesh_command_line(bitemesh_mpi bitemesh-mpi)
  target_link_libraries(bitemesh_mpi PRIVATE bitemesh::parallel_mpi)
  target_compile_definitions(bitemesh_mpi PRIVATE BITEMESH_MPI_DRIVER=1)
endif()
