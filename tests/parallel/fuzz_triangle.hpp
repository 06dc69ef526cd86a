// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The pipeline fuzzer's triangle (tests/fuzz/corpus/pipeline/crash-dropped-segment-point): with
// three parts, the conflict resolution across seams drops a point of the last part that lies on a
// boundary segment. Shared by the parallel and the distributed tests.
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh::test {

inline Domain fuzz_triangle() {
  Domain d;
  d.source = "fuzz triangle";
  d.vertices = {{0.0, 0.0}, {0.0, 120.0 / 255}, {128.0 / 255, 40.0 / 255}};
  d.vertex_markers = {0, 0, 0};
  d.segments = {{0, 1}, {1, 2}, {2, 0}};
  d.segment_markers = {1, 1, 1};
  return d;
}

inline FunctionField fuzz_triangle_metric() {
  return FunctionField([](const Vec2&) { return metric_isotropic(0.02 + 0.3 * 14 / 255.0); }, "iso");
}

}  // namespace bitemesh::test
