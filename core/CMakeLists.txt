# SPDX-License-Identifier: BSD-3-Clause
# core/: the sequential mesher and its vocabulary. No TBB, no MPI, no global state.
bitemesh_library(bitemesh_core core
  # the vocabulary and the pipeline: errors, stages, the two entry points
  src/error.cpp src/generate.cpp src/inputs.cpp src/pipeline.cpp src/vertex_target.cpp
  # the metric algebra of Section 4, exact predicates, ellipse geometry
  src/algebra/ellipse.cpp src/algebra/exact_sum.cpp src/algebra/metric.cpp src/algebra/metric_distance.cpp src/algebra/predicates.cpp
  # domains, their validation, curves and local feature size
  src/domain/boundary_curves.cpp src/domain/domain.cpp src/domain/lfs.cpp
  # metric fields and the control spacing (step 1)
  src/fields/background_field.cpp src/fields/control_spacing.cpp src/fields/control_spacing_steps.cpp
  src/fields/hessian_field.cpp src/fields/mesh_locator.cpp src/fields/metric_field.cpp src/fields/transfer.cpp src/fields/metric_presets.cpp
  # biting (steps 2-5) and gap filling
  src/biting/biter.cpp src/biting/gap_filling.cpp src/biting/edge_collapse.cpp
  # the triangulation of the packing (step 6): Delaunay, CDT, metric flips, smoothing
  src/triangulation/cdt.cpp src/triangulation/collapse.cpp src/triangulation/metric_flips.cpp src/triangulation/smoothing.cpp src/triangulation/triangulation.cpp
  # measures: quality (Section 5.3) and the mesh validator
  src/quality/mesh_validator.cpp src/quality/quality.cpp
  # readers and writers
  src/io/atomic_file.cpp src/io/gmsh_binary.cpp src/io/medit_io.cpp src/io/meshb.cpp src/io/mesh_formats.cpp src/io/poly_io.cpp src/io/svg.cpp)
# The version header, from the project's version.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/bitemesh/core/version.hpp @ONLY)
target_include_directories(bitemesh_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
# core/src: its private headers, by concern (e.g. "biting/candidate_queue.hpp").
target_include_directories(bitemesh_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Eigen's fixed-size types are part of the public API; muparser is an implementation detail.
find_package(muparser REQUIRED)
# index's header is in public ones (lfs.hpp, background_field.hpp): linked PUBLIC.
target_link_libraries(bitemesh_core PUBLIC Eigen3::Eigen bitemesh_index PRIVATE muparser::muparser)
