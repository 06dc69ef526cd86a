# SPDX-License-Identifier: BSD-3-Clause
# parallel/: decomposition into subregions, seam protection, concurrent biting on oneTBB, stitching,
# and the MPI driver. The only folder that includes TBB; it depends on core/ and index/, and in the
# library only the C API (capi/) depends on it.
find_package(TBB REQUIRED)
bitemesh_library(bitemesh_parallel parallel
  src/partition.cpp
  src/arena.cpp
  src/subregions.cpp
  src/exchange.cpp
  src/seam_band.cpp
  src/stitch.cpp
  src/generate.cpp
  src/report.cpp
  src/pieces.cpp
  src/piece_report.cpp)
# nlohmann's JSON is header-only and used inside report.cpp alone: a build-time need, not one that
# consumers of the installed library inherit.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(bitemesh_parallel PUBLIC bitemesh_core bitemesh_index PRIVATE TBB::tbb TBB::tbbmalloc
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# The MPI driver (bitemesh/parallel/mpi.hpp): the same pipeline with its subregions spread over the
# processes of a communicator. A library of its own, so that bitemesh::parallel never needs MPI;
# the only file that includes <mpi.h> is src/mpi.cpp.
if(BITEMESH_MPI)
  # MPI's C API, called from C++ (the C++ bindings were removed from MPI 3).
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    bitemesh_library(bitemesh_parallel_mpi parallel_mpi src/mpi.cpp)
    target_link_libraries(bitemesh_parallel_mpi PUBLIC bitemesh_parallel MPI::MPI_CXX)
    # <mpi.h> from C++ pulls in the C++ bindings unless told not to.
    target_compile_definitions(bitemesh_parallel_mpi PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
    message(STATUS "bitemesh: MPI driver on (MPI ${MPI_CXX_VERSION})")
  else()
    message(STATUS "bitemesh: MPI not found; no MPI driver (install libopenmpi-dev)")
  endif()
endif()
