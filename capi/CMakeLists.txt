# SPDX-License-Identifier: BSD-3-Clause
# capi/: the C API (bitemesh/bitemesh.h) for C, Fortran and anything that calls C: opaque handles,
# status codes, no exception across it. A thin shell over the library: it meshes through the
# parallel pipeline as the command line does, and reads inputs with core/inputs.hpp.
add_library(bitemesh_capi STATIC src/c_api.cpp)
add_library(bitemesh::capi ALIAS bitemesh_capi)
set_target_properties(bitemesh_capi PROPERTIES
  EXPORT_NAME capi
  OUTPUT_NAME bitemesh_capi
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(bitemesh_capi PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bitemesh_capi PRIVATE bitemesh_parallel bitemesh_core)
bitemesh_warnings(bitemesh_capi)
