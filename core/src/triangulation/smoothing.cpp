// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/triangulation/smoothing.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "bitemesh/core/algebra/predicates.hpp"
#include "bitemesh/core/quality/quality.hpp"

namespace bitemesh {

SmoothReport smooth_vertices(std::vector<Vec2>& x, std::vector<Metric>& m,
                             std::span<const std::array<std::uint32_t, 3>> t2v, std::span<const std::uint8_t> movable,
                             const MetricField& spacing, const SmoothOptions& options) {
  SmoothReport report;
  const std::size_t nv = x.size();
  // Vertex -> triangles, compressed.
  std::vector<std::uint32_t> offset(nv + 1, 0), star;
  for (const auto& t : t2v)
    for (const std::uint32_t v : t) ++offset[v + 1];
  for (std::size_t v = 0; v < nv; ++v) offset[v + 1] += offset[v];
  star.resize(offset[nv]);
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (std::uint32_t t = 0; t < t2v.size(); ++t)
      for (const std::uint32_t v : t2v[t]) star[fill[v]++] = t;
  }
  // The star's worst Q and the harmonic mean of its Qs with vertex v at p (metric mp); both 0 if
  // a triangle is not positive.
  struct StarQuality {
    double worst = 0.0, harmonic = 0.0;
  };
  auto star_quality = [&](std::uint32_t v, const Vec2& p, const Metric& mp) {
    StarQuality sq{1.0, 0.0};
    double inverse_sum = 0.0;
    for (std::uint32_t k = offset[v]; k < offset[v + 1]; ++k) {
      const auto& t = t2v[star[k]];
      std::array<Vec2, 3> q{x[t[0]], x[t[1]], x[t[2]]};
      std::array<Metric, 3> mm{m[t[0]], m[t[1]], m[t[2]]};
      for (int i = 0; i < 3; ++i)
        if (t[i] == v) q[i] = p, mm[i] = mp;
      if (orient2d(q[0], q[1], q[2]) <= 0) return StarQuality{};
      const double qt = triangle_quality(q[0], q[1], q[2], (mm[0] + mm[1] + mm[2]) / 3.0);
      if (!(qt > 0.0)) return StarQuality{};
      sq.worst = std::min(sq.worst, qt);
      inverse_sum += 1.0 / qt;
    }
    sq.harmonic = static_cast<double>(offset[v + 1] - offset[v]) / inverse_sum;
    return sq;
  };
  std::uint32_t hint = MetricField::kNoHint;  // the trial points of a vertex are near each other
  for (int pass = 0; pass < options.passes; ++pass) {
    ++report.passes;
    // The vertices to try: those of every triangle worse than `below`, so that a bad triangle's
    // neighbours can make room for it.
    std::vector<std::uint8_t> active(nv, 0);
    for (const auto& t : t2v) {
      const Metric avg = (m[t[0]] + m[t[1]] + m[t[2]]) / 3.0;
      if (triangle_quality(x[t[0]], x[t[1]], x[t[2]], avg) < options.below)
        for (const std::uint32_t u : t)
          for (std::uint32_t k = offset[u]; k < offset[u + 1]; ++k)
            for (const std::uint32_t w : t2v[star[k]]) active[w] = 1;
    }
    std::size_t moved = 0;
    for (std::uint32_t v = 0; v < nv; ++v) {
      if (!movable[v] || !active[v] || offset[v] == offset[v + 1]) continue;
      const StarQuality now = star_quality(v, x[v], m[v]);
      // A star with a triangle below `rescue_below` raises its worst; any other raises its
      // harmonic mean and keeps its worst at least min(now, rescue_below).
      const bool rescue = now.worst < options.rescue_below;
      const double floor = std::min(now.worst, options.rescue_below);
      // Two targets, averaged over the opposite edges (j, k) of the star (v, j, k counter-clockwise):
      // the apex whose edges to j and k are one unit long (sizes), and the apex of the equilateral
      // triangle on jk (shape), both in the frame of the edge's metric me^{1/2}.
      Vec2 unit(0, 0), equilateral(0, 0);
      for (std::uint32_t k = offset[v]; k < offset[v + 1]; ++k) {
        const auto& t = t2v[star[k]];
        const int i = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
        const Vec2 &pj = x[t[(i + 1) % 3]], &pk = x[t[(i + 2) % 3]];
        const Metric me = 0.5 * (m[t[(i + 1) % 3]] + m[t[(i + 2) % 3]]);
        const Metric s = metric_sqrt(me), w = metric_inv_sqrt(me);
        const Vec2 e = s * (pk - pj);
        const double len = e.norm();
        const Vec2 left = w * Vec2(-e.y(), e.x());  // the edge turned left, back in the plane
        const double height = len > 0.0 ? std::sqrt(std::max(0.0, 1.0 - 0.25 * len * len)) / len : 0.0;
        unit += 0.5 * (pj + pk) + height * left;
        equilateral += 0.5 * (pj + pk) + (std::sqrt(3.0) / 2.0) * left;
      }
      const double n = static_cast<double>(offset[v + 1] - offset[v]);
      unit /= n;
      equilateral /= n;
      // Keep the best of a few steps towards either target, then of a compass search round it, if
      // it beats the current star. The steps towards the targets alone stopped short of the
      // star's optimum where the metric turns or grades within a star (docs/conformity.md,
      // "Smoothing by compass search"). Trials take the vertex's metric from a linear model of the
      // log-metric round it (two differences along its unit axes: 3 spacing evaluations a vertex,
      // where one a trial cost 1900 instructions each on naca0012 --metric wall); the winner is
      // judged again in the spacing's own metric at its place before it moves.
      const double goal = rescue ? now.worst : now.harmonic;
      const Metric w = metric_inv_sqrt(m[v]);
      const double h = options.compass > 0.0 ? options.compass : 0.1;
      const Vec2 d1 = h * (w * Vec2(1, 0)), d2 = h * (w * Vec2(0, 1));
      const std::array<Metric, 3> probe{spacing.at_near(x[v], hint), spacing.at_near(x[v] + d1, hint),
                                        spacing.at_near(x[v] + d2, hint)};
      const bool valid = is_valid_metric(probe[0]) && is_valid_metric(probe[1]) && is_valid_metric(probe[2]);
      const Metric l0 = metric_log(valid ? probe[0] : m[v]);  // else a constant model
      const Metric j1 = valid ? Metric((metric_log(probe[1]) - l0) / h) : Metric::Zero();
      const Metric j2 = valid ? Metric((metric_log(probe[2]) - l0) / h) : Metric::Zero();
      const Metric to_unit = metric_sqrt(m[v]);  // the plane -> the vertex's unit frame
      double best = goal + 1e-9;
      Vec2 best_p = x[v];
      auto try_at = [&](const Vec2& p) {
        const Vec2 u = to_unit * (p - x[v]);
        const StarQuality trial = star_quality(v, p, metric_exp(l0 + u.x() * j1 + u.y() * j2));
        if (!rescue && trial.worst < floor) return;
        const double q = rescue ? trial.worst : trial.harmonic;
        if (q > best) {
          best = q;
          best_p = p;
        }
      };
      for (const Vec2& target : {unit, equilateral})
        for (const double step : {1.0, 0.5, 0.25}) try_at(x[v] + step * (target - x[v]));
      if (options.compass > 0.0) {
        // A star being rescued searches on, three rounds more, down to steps of compass / 81: it
        // is rare, and its worst triangle may be the mesh's worst.
        const int rounds = rescue ? 4 : 1;
        for (int r = 0; r < rounds; ++r) {
          const Vec2 from = best_p;
          const double scale = options.compass / std::pow(3.0, r);
          for (const double step : {scale, scale / 3.0})
            for (const Vec2& d : {Vec2(1, 0), Vec2(-1, 0), Vec2(0, 1), Vec2(0, -1)}) try_at(from + step * (w * d));
        }
      }
      if (best_p == x[v]) continue;
      const Metric mp = spacing.at_near(best_p, hint);
      if (!is_valid_metric(mp)) continue;
      const StarQuality exact = star_quality(v, best_p, mp);
      if ((!rescue && exact.worst < floor) || (rescue ? exact.worst : exact.harmonic) <= goal + 1e-9) continue;
      x[v] = best_p;
      m[v] = mp;
      ++moved;
    }
    report.moves += moved;
    if (moved == 0) break;
  }
  return report;
}

}  // namespace bitemesh
