# parallel/: decomposition into subregions, seam protection, concurrent biting on oneTBB, stitching,
# and the C API (bitemesh.h), which meshes through the parallel pipeline as the command line does.
# The only folder that includes TBB; it depends on core/ and index/, and nothing in the library
# depends on it.
find_package(TBB REQUIRED)
add_library(bitemesh_parallel STATIC
  src/partition.cpp
  src/generate.cpp
  src/c_api.cpp)
add_library(bitemesh::parallel ALIAS bitemesh_parallel)
set_target_properties(bitemesh_parallel PROPERTIES
  EXPORT_NAME parallel
  OUTPUT_NAME bitemesh_parallel
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(bitemesh_parallel PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(bitemesh_parallel PUBLIC cxx_std_20)
target_link_libraries(bitemesh_parallel PUBLIC bitemesh_core bitemesh_index PRIVATE TBB::tbb TBB::tbbmalloc)
bitemesh_warnings(bitemesh_parallel)
