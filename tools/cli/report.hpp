// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The reports of the commands: JSON (nlohmann) for --report, and the summary that `bitemesh mesh`
// prints.
#include <nlohmann/json.hpp>

#include <string>

#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/parallel/generate.hpp"

namespace bitemesh::cli {

using Json = nlohmann::ordered_json;

// The summary of a quality report (no per-element arrays).
Json quality_json(const QualityReport& q);

// Everything a run of `bitemesh mesh` measured: counts, timings, the biter's, the flips', the
// boundary's, the parallel layer's and the quality report.
Json mesh_json(const std::string& domain, const std::string& metric, const Result& r, const parallel::ParallelReport& pr);

// The lines `bitemesh mesh` prints after a run (alpha: the gradation it ran with).
void print_mesh_summary(const Domain& domain, const std::string& metric, const Result& r,
                        const parallel::ParallelReport& pr, double alpha);

}  // namespace bitemesh::cli
