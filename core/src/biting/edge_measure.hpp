// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The length of an edge as the repairs after triangulation measure it (gap filling, short-edge
// collapse): Simpson's rule over the metric at its ends and at its midpoint. Def 4.1 takes the
// ends alone, which miss how the metric turns or grades between them: an edge across a thin
// shock has both ends outside it, and a chord of a turning layer is off both ends' long axes.

#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh::detail {

class EdgeMeasure {
 public:
  EdgeMeasure(const MetricField& spacing, const Domain& domain) : spacing_(spacing), domain_(domain) {}

  double operator()(const Vec2& p, const Metric& mp, const Vec2& q, const Metric& mq) {
    // Ends with the same metric (to 1 %): the metric is taken as constant along the edge, and the
    // midpoint is not evaluated (on a uniform metric, every edge).
    if ((mp - mq).squaredNorm() < 1e-4 * mp.squaredNorm()) return edge_length(p, mp, q, mq);
    const Vec2 d = q - p;
    const Metric mm = spacing_.at_near(0.5 * (p + q), hint_);
    if (!is_valid_metric(mm)) validate_metric(mm, {domain_.source, 0, "spacing at an edge's midpoint"});
    return (metric_length(mp, d) + 4.0 * metric_length(mm, d) + metric_length(mq, d)) / 6.0;
  }

 private:
  const MetricField& spacing_;
  const Domain& domain_;
  std::uint32_t hint_ = MetricField::kNoHint;
};

}  // namespace bitemesh::detail
