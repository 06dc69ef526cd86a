# core/: the sequential mesher and its vocabulary. No TBB, no MPI, no global state.
add_library(bitemesh_core STATIC
  src/error.cpp
  src/metric.cpp
  src/metric_distance.cpp
  src/predicates.cpp
  src/domain.cpp
  src/poly_io.cpp
  src/metric_field.cpp
  src/medit_io.cpp
  src/background_field.cpp
  src/lfs.cpp
  src/control_spacing.cpp
  src/control_spacing_steps.cpp
  src/hessian_field.cpp
  src/triangulation.cpp
  src/cdt.cpp
  src/metric_flips.cpp
  src/mesh_validator.cpp
  src/quality.cpp
  src/atomic_file.cpp
  src/svg.cpp
  src/mesh_formats.cpp
  src/ellipse.cpp
  src/biter.cpp
  src/pipeline.cpp
  src/generate.cpp
  src/inputs.cpp
  src/gap_filling.cpp
  src/metric_presets.cpp
  src/smoothing.cpp
  src/boundary_curves.cpp)
add_library(bitemesh::core ALIAS bitemesh_core)
set_target_properties(bitemesh_core PROPERTIES
  EXPORT_NAME core
  OUTPUT_NAME bitemesh_core
  POSITION_INDEPENDENT_CODE ON)
# The version header, from the project's version.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/bitemesh/core/version.hpp @ONLY)
target_include_directories(bitemesh_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(bitemesh_core PUBLIC cxx_std_20)
# Eigen's fixed-size types are part of the public API; muparser is an implementation detail.
find_package(muparser REQUIRED)
# index's header is in public ones (lfs.hpp, background_field.hpp): linked PUBLIC.
target_link_libraries(bitemesh_core PUBLIC Eigen3::Eigen bitemesh_index PRIVATE muparser::muparser)
bitemesh_warnings(bitemesh_core)
