// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The summary that `bitemesh mesh` prints (the JSON reports are the library's:
// bitemesh/parallel/report.hpp).
#include <string>

#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "bitemesh/parallel/report.hpp"

namespace bitemesh::cli {

// The lines `bitemesh mesh` prints after a run (alpha: the gradation it ran with; sizes: the
// mesh's, r.mesh's or a partitioned run's whole mesh's).
void print_mesh_summary(const Domain& domain, const std::string& metric, const Result& r,
                        const parallel::ParallelReport& pr, double alpha, const parallel::MeshSizes& sizes);

}  // namespace bitemesh::cli
