# SPDX-License-Identifier: BSD-3-Clause
# capi/: the C API (bitemesh/bitemesh.h) for C, Fortran and anything that calls C: opaque handles,
# status codes, no exception across it. A thin shell over the library: it meshes through the
# parallel pipeline as the command line does, and reads inputs with core/inputs.hpp.
bitemesh_library(bitemesh_capi capi src/c_api.cpp)
target_link_libraries(bitemesh_capi PRIVATE bitemesh_parallel bitemesh_core)
