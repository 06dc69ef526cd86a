// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The JSON report of a run, as text: what `bitemesh mesh --report` and `bitemesh quality --report`
/// write, and what the Python module's Mesh.report holds. One writer, so that every shell reports
/// the same fields with the same names.

#include <cstdint>
#include <string>

#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/core/vertex_target.hpp"
#include "bitemesh/parallel/generate.hpp"

namespace bitemesh::parallel {

/// The summary of a quality report (no per-element arrays), one JSON object.
/// \param indent  as nlohmann::json::dump: -1 for one line
std::string quality_report_json(const QualityReport& q, int indent = -1);

/// A target vertex count and what generate_to_vertex_count() made of it.
struct TargetSummary {
  double asked = 0.0;
  VertexTargetReport report;
};

/// The sizes of a run's mesh: r.mesh's, or where no process holds it (a partitioned run) the
/// whole mesh's, from PartitionedResult.
struct MeshSizes {
  std::uint64_t vertices = 0, triangles = 0, boundary_edges = 0;
  static MeshSizes of(const Mesh& m) { return {m.vertices.size(), m.t2v.size(), m.e2v.size()}; }
};

/// Everything a run measured: counts, timings, the biter's, the flips', the boundary's, the
/// parallel layer's and both quality reports; `target` (if not null) as "target_vertices".
/// \param domain, metric  what describe() and Domain::source say of the inputs
/// \param sizes  the mesh's (null: r.mesh's)
std::string mesh_report_json(const std::string& domain, const std::string& metric, const Result& r,
                             const ParallelReport& pr, const TargetSummary* target = nullptr, int indent = 2,
                             const MeshSizes* sizes = nullptr);

}  // namespace bitemesh::parallel
