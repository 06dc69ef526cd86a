// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// What a user names on a command line or through the C API, made into the library's values: a
/// domain from a name or a file, a metric from one of its sources, and mmg2d's size options as
/// SpacingOptions. The command line and the C API both call these, so they accept and refuse the
/// same things with the same messages.

#include <memory>
#include <string>
#include <vector>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/mesh.hpp"

namespace bitemesh {

/// Whether `path` names a mesh file by its extension: .mesh, .meshb or .msh.
bool is_mesh_path(const std::string& path);
/// A mesh file by its extension: Medit (.mesh, .meshb) or .msh (Gmsh's, or FreeFem's own).
/// \throws InvalidInput naming the file and line.
Mesh read_mesh_path(const std::string& path);

/// A domain from a built-in name (builtin_domain), a Triangle .poly, or the boundary of a mesh
/// (domain_from_mesh_boundary) in a Medit .mesh or .meshb or a .msh (Gmsh's, or FreeFem's own), by
/// the extension. Not validated (prepare() does it).
/// \param mesh  if not null and spec is a mesh file, receives the mesh read (load_metric() can then
///              take it as the background instead of reading the file again)
/// \throws InvalidInput naming the file and line, or the unknown name.
Domain load_domain(const std::string& spec, Mesh* mesh = nullptr);

/// Where the numerical metric comes from: at most one of preset, size, h1/h2(/theta), sol and
/// hessian; none is geometry only.
struct MetricSource {
  std::string preset;         ///< builtin_metric(), scaled to the domain
  std::string size;           ///< isotropic size h(x, y), an expression
  std::string h1, h2;         ///< radii h1(x, y) along theta and h2(x, y) across it, expressions ...
  std::string theta = "0";    ///< ... and the direction theta(x, y) of h1, radians
  std::string sol;            ///< a Medit .sol at the background's vertices: sizes (type 1) or tensors (type 3)
  /// .sol (.solb) files at the background's vertices, each a scalar or a vector field (each
  /// component a field): the metric of their Hessians, intersected (HessianField).
  std::vector<std::string> hessian;
  double hessian_error = 0.01;  ///< the interpolation error the Hessian's metric asks for
  /// > 0: the Hessian metric Lp-normalised to this many vertices instead (HessianOptions), p = lp.
  double hessian_vertices = 0.0;
  double lp = 2.0;
  /// Which solution of the .sol (sol or hessian) to read, where it holds several: 1-based, 0 for
  /// the only one that fits (SolSelect).
  int sol_field = 0;
  /// The .mesh that sol or hessian lives on; empty: the domain's own file when that is a .mesh.
  std::string background;
};

/// The field `source` names, for `domain` (read from `domain_spec`); null for geometry only.
/// `domain_mesh`: the mesh load_domain() read from domain_spec, if any; where it is the
/// background, it is moved from instead of reading the file again.
/// \throws InvalidInput for two sources, half of a pair, a background without a .sol, or a .sol
///         without a mesh; what the readers and ExpressionField throw.
std::unique_ptr<MetricField> load_metric(const MetricSource& source, const Domain& domain, const std::string& domain_spec,
                                         Mesh* domain_mesh = nullptr);

/// mmg2d's gradation as Def 4.19's alpha: hgrad g >= 1 gives alpha = g - 1; -1 (mmg2d's "none")
/// and 0 turn the smoothing off. \throws InvalidInput for any other value (naming `option`).
double alpha_of_hgrad(double hgrad, const std::string& option = "hgrad");

/// mmg2d's hmax: 0 (or less) is no bound, i.e. infinity.
double hmax_of(double hmax);

/// The candidate rule by its name: layer or closest. \throws InvalidInput naming `option`.
CandidateRule candidate_rule_of(const std::string& name, const std::string& option = "rule");

/// The gradation space by its name: physical, metric or mixed. \throws InvalidInput naming `option`.
SpacingOptions::GradationSpace gradation_space_of(const std::string& name, const std::string& option = "gradation_space");

}  // namespace bitemesh
