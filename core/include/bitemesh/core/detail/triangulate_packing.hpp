// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Test and benchmark hooks of triangulate() (pipeline.hpp), not part of the API users call.

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/mesh.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"

namespace bitemesh::detail {

/// One triangulation of a packing, without gap filling or smoothing: the constrained Delaunay
/// triangulation of its points with the domain's holes removed, then metric flips; finished
/// (references, corners) as triangulate() + finish() would. The packing is left as it is, so a test
/// can fill gaps in it and triangulate again.
Mesh triangulate_packing(const Domain& domain, const Packing& packing, const FlipOptions& flips = {});

}  // namespace bitemesh::detail
