// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/domain/lfs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bitemesh {

LocalFeatureSize::LocalFeatureSize(const Domain& d, double curve_turn, const CornerMetric& corner_metric)
    : vertices_(d.vertices), segments_(d.segments), curve_turn_(curve_turn) {
  const std::size_t nv = vertices_.size(), ns = segments_.size();
  segment_curve_.assign(ns, Domain::kNoCurve);
  tau_.assign(ns, 0.0);
  std::vector<bool> vertex_feature(nv, true);
  if (d.segment_curves.size() == ns && ns > 0) {
    // Group the segments by curve id, then walk each group as one chain. A group that is not one
    // simple chain (only a hand-made domain could give one) stays a set of separate features.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> by_curve;  // (curve id, segment)
    for (std::uint32_t s = 0; s < ns; ++s)
      if (d.segment_curves[s] != Domain::kNoCurve) by_curve.push_back({d.segment_curves[s], s});
    std::sort(by_curve.begin(), by_curve.end());
    constexpr std::uint32_t kNone = 0xffffffffu;
    std::vector<std::array<std::uint32_t, 2>> adj(nv, {kNone, kNone});  // a group's segments at each vertex
    std::vector<std::uint32_t> chain;
    auto root_at = [&](std::uint32_t v) { return metric_sqrt(corner_metric(vertices_[v])); };  // M^{1/2}
    auto angle = [](const Vec2& u, const Vec2& w) { return std::atan2(std::abs(u.x() * w.y() - u.y() * w.x()), u.dot(w)); };
    // A corner's turn is the smaller of its turns in the plane and in the numerical metric there
    // (u and w mapped by M^{1/2}): a corner that the metric opens up is no corner.
    auto turn_at = [&](std::uint32_t in, std::uint32_t v, std::uint32_t out) {
      const auto& a = segments_[in];
      const auto& b = segments_[out];
      const Vec2 u = vertices_[v] - vertices_[a[0] == v ? a[1] : a[0]];
      const Vec2 w = vertices_[b[0] == v ? b[1] : b[0]] - vertices_[v];
      const double t = angle(u, w);
      if (t < curve_turn_ || !corner_metric) return t;
      const Metric r = root_at(v);
      return std::min(t, angle(r * u, r * w));
    };
    auto in_metric = [&](std::uint32_t v, const Vec2& dir) -> Vec2 {
      return corner_metric ? Vec2((root_at(v) * dir).normalized()) : dir;
    };
    for (std::size_t lo = 0; lo < by_curve.size();) {
      std::size_t hi = lo;
      while (hi < by_curve.size() && by_curve[hi].first == by_curve[lo].first) ++hi;
      bool simple = true;
      for (std::size_t i = lo; i < hi && simple; ++i)
        for (const std::uint32_t v : segments_[by_curve[i].second]) {
          auto& slot = adj[v];
          if (slot[0] == kNone) slot[0] = by_curve[i].second;
          else if (slot[1] == kNone) slot[1] = by_curve[i].second;
          else simple = false;
        }
      // The chain starts at an end (a vertex with one of the group's segments), or, closed, at the
      // first vertex of the group's lowest segment.
      std::uint32_t start = segments_[by_curve[lo].second][0];
      std::size_t ends = 0;
      for (std::size_t i = lo; i < hi && simple; ++i)
        for (const std::uint32_t v : segments_[by_curve[i].second])
          if (adj[v][1] == kNone && adj[v][0] == by_curve[i].second) {
            if (ends++ == 0 || v < start) start = v;
          }
      simple = simple && (ends == 0 || ends == 2);
      chain.clear();
      if (simple) {
        std::uint32_t v = start, s = adj[start][0];
        while (chain.size() <= hi - lo) {
          chain.push_back(s);
          v = segments_[s][0] == v ? segments_[s][1] : segments_[s][0];
          const std::uint32_t next = adj[v][0] == s ? adj[v][1] : adj[v][0];
          if (next == kNone || v == start) break;
          s = next;
        }
        simple = chain.size() == hi - lo;
      }
      if (simple) {
        Curve c;
        c.first = start;
        c.closed = ends == 0;
        {
          const auto& s0 = segments_[chain.front()];
          c.first_dir = (vertices_[s0[0] == start ? s0[1] : s0[0]] - vertices_[start]).normalized();
          c.first_dir_m = in_metric(start, c.first_dir);
        }
        const auto id = static_cast<std::uint32_t>(curves_.size());
        double tau = 0.0;
        std::uint32_t v = start;
        for (std::size_t i = 0; i < chain.size(); ++i) {
          const std::uint32_t s = chain[i];
          if (i > 0) {
            const double t = turn_at(chain[i - 1], v, s);
            tau += t;
            if (t < curve_turn_) vertex_feature[v] = false;  // inside the curve: no feature
          }
          segment_curve_[s] = id;
          tau_[s] = tau;
          v = segments_[s][0] == v ? segments_[s][1] : segments_[s][0];
        }
        c.last = v;
        c.last_tau = tau;
        {
          const auto& s1 = segments_[chain.back()];
          c.last_dir = (vertices_[s1[0] == v ? s1[1] : s1[0]] - vertices_[v]).normalized();
          c.last_dir_m = in_metric(v, c.last_dir);
        }
        if (c.closed) {
          const double t = turn_at(chain.back(), start, chain.front());
          c.total = tau + t;
          if (t < curve_turn_) vertex_feature[start] = false;
        }
        curves_.push_back(c);
      }
      for (std::size_t i = lo; i < hi; ++i)
        for (const std::uint32_t v : segments_[by_curve[i].second]) adj[v] = {kNone, kNone};
      lo = hi;
    }
  }
  std::vector<index::Box> boxes;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (vertex_feature[v]) features_.push_back(v);
  for (std::size_t s = 0; s < ns; ++s) features_.push_back(static_cast<std::uint32_t>(nv + s));
  boxes.reserve(features_.size());
  for (const std::uint32_t f : features_) {
    const Vec2 a = f < nv ? vertices_[f] : vertices_[segments_[f - nv][0]];
    const Vec2 b = f < nv ? vertices_[f] : vertices_[segments_[f - nv][1]];
    boxes.push_back(index::Box::spanning(a.x(), a.y(), b.x(), b.y()));
  }
  tree_ = index::BoxTree(boxes);
  if (nv > 0) {
    Vec2 lo = vertices_[0], hi = lo;
    for (const Vec2& v : vertices_) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    if ((hi - lo).norm() > 0) fallback_ = (hi - lo).norm();
  }
}

double LocalFeatureSize::distance(std::uint32_t f, const Vec2& p) const {
  const auto nv = static_cast<std::uint32_t>(vertices_.size());
  if (f < nv) return (vertices_[f] - p).norm();
  const Vec2 &a = vertices_[segments_[f - nv][0]], &b = vertices_[segments_[f - nv][1]];
  const Vec2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

double LocalFeatureSize::turn_between(std::uint32_t s, std::uint32_t t) const {
  const Curve& c = curves_[segment_curve_[s]];
  const double delta = std::abs(tau_[s] - tau_[t]);
  return c.closed ? std::min(delta, c.total - delta) : delta;
}

std::array<LocalFeatureSize::End, 2> LocalFeatureSize::ends(std::uint32_t s) const {
  if (segment_curve_[s] == Domain::kNoCurve) {
    const Vec2 d = (vertices_[segments_[s][1]] - vertices_[segments_[s][0]]).normalized();
    return {End{segments_[s][0], 0.0, d, d}, End{segments_[s][1], 0.0, -d, -d}};
  }
  const Curve& c = curves_[segment_curve_[s]];
  return {End{c.first, tau_[s], c.first_dir, c.first_dir_m}, End{c.last, c.last_tau - tau_[s], c.last_dir, c.last_dir_m}};
}

bool LocalFeatureSize::incident(std::uint32_t f, std::uint32_t g) const {
  const auto nv = static_cast<std::uint32_t>(vertices_.size());
  if (f == g) return true;
  if (f < nv && g < nv) return false;
  if (f >= nv && g >= nv) {
    const std::uint32_t a = f - nv, b = g - nv;
    const auto &s = segments_[a], &t = segments_[b];
    if (s[0] == t[0] || s[0] == t[1] || s[1] == t[0] || s[1] == t[1]) return true;
    if (segment_curve_[a] != Domain::kNoCurve && segment_curve_[a] == segment_curve_[b])
      return turn_between(a, b) < curve_turn_;
    // Two curves that meet at a corner: the piece of each within curve_turn of the corner is one
    // nearly straight feature through it, as two segments sharing an endpoint are in Ruppert's lfs.
    for (const End& x : ends(a))
      for (const End& y : ends(b))
        if (x.vertex == y.vertex && x.turn < curve_turn_ && y.turn < curve_turn_ &&
            (x.dir.dot(y.dir) < 0.5 || x.dir_m.dot(y.dir_m) < 0.5))
          return true;
    return false;
  }
  const std::uint32_t v = f < nv ? f : g;
  const std::uint32_t i = (f < nv ? g : f) - nv;
  const auto& s = segments_[i];
  if (s[0] == v || s[1] == v) return true;
  for (const End& x : ends(i))  // a corner at the curve's end, and a chord near it
    if (x.vertex == v && x.turn < curve_turn_) return true;
  return false;
}

double LocalFeatureSize::box_distance(std::uint32_t f, const Vec2& p) const {
  const auto nv = static_cast<std::uint32_t>(vertices_.size());
  const Vec2 a = f < nv ? vertices_[f] : vertices_[segments_[f - nv][0]];
  const Vec2 b = f < nv ? vertices_[f] : vertices_[segments_[f - nv][1]];
  const Vec2 lo = a.cwiseMin(b), hi = a.cwiseMax(b);
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return std::hypot(dx, dy);
}

double LocalFeatureSize::at_brute_force(const Vec2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < features_.size(); ++i)
    for (std::size_t j = i + 1; j < features_.size(); ++j)
      if (!incident(features_[i], features_[j]))
        best = std::min(best, std::max(distance(features_[i], p), distance(features_[j], p)));
  return std::isfinite(best) ? best : fallback_;
}

double LocalFeatureSize::at(const Vec2& p, double cap) const {
  const std::size_t total = features_.size();
  struct Near {
    double d;
    std::uint32_t f;
  };
  std::vector<std::uint32_t> ids;
  std::vector<Near> near;
  // The earlier features, summarised: each curve by its segments of least and greatest turn (tau),
  // every other feature as itself. A segment is incident to every earlier one of its curve exactly
  // when it is to those two: incidence on one open curve is |tau difference| < curve_turn (or a
  // shared end, only between neighbours), and the turn from a curve's end grows monotonically
  // along it, so the extremes are the least incident. On a closed curve the turns are taken
  // relative to the curve's first (nearest) segment, wrapped to half a turn either way, so that the
  // extremes are those of the arc seen around p (an approximation only when that arc passes half
  // of the curve's total turn). This replaced a test of all pairs,
  // which took minutes on a fine circle (700 chords within one turn of any point: 8 minutes for a
  // 20000-gon at h = 0.003).
  struct Extremes {
    std::uint32_t curve, lo, hi;
    double base, u_lo, u_hi;  // turns relative to the first segment seen (base)
  };
  std::vector<std::uint32_t> plain;
  std::vector<Extremes> curves;
  const auto nv = static_cast<std::uint32_t>(vertices_.size());
  for (std::size_t k = 16;; k *= 4) {
    k = std::min(k, total);
    ids.clear();
    tree_.query_nearest(p.x(), p.y(), static_cast<unsigned>(k), ids);
    near.clear();
    double frontier = 0.0;  // the largest box distance examined: no unexamined feature is nearer
    for (const std::uint32_t id : ids) {
      const std::uint32_t f = features_[id];
      near.push_back({distance(f, p), f});
      frontier = std::max(frontier, box_distance(f, p));
    }
    std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) { return a.d < b.d || (a.d == b.d && a.f < b.f); });
    // The first j with a non-incident i < j gives lfs = d_j.
    double answer = std::numeric_limits<double>::infinity();
    plain.clear();
    curves.clear();
    for (std::size_t j = 0; j < near.size(); ++j) {
      const std::uint32_t f = near[j].f;
      bool found = false;
      for (const std::uint32_t g : plain)
        if (!incident(g, f)) {
          found = true;
          break;
        }
      for (std::size_t c = 0; c < curves.size() && !found; ++c)
        found = !incident(nv + curves[c].lo, f) || !incident(nv + curves[c].hi, f);
      if (found) {
        answer = near[j].d;
        break;
      }
      const std::uint32_t s = f - nv;
      if (f < nv || segment_curve_[s] == Domain::kNoCurve) {
        plain.push_back(f);
        continue;
      }
      auto it = std::find_if(curves.begin(), curves.end(), [&](const Extremes& e) { return e.curve == segment_curve_[s]; });
      if (it == curves.end()) {
        curves.push_back({segment_curve_[s], s, s, tau_[s], 0.0, 0.0});
      } else {
        const Curve& cv = curves_[segment_curve_[s]];
        double u = tau_[s] - it->base;
        if (cv.closed) {
          if (u > 0.5 * cv.total) u -= cv.total;
          if (u < -0.5 * cv.total) u += cv.total;
        }
        if (u < it->u_lo) it->lo = s, it->u_lo = u;
        if (u > it->u_hi) it->hi = s, it->u_hi = u;
      }
    }
    if (answer <= frontier) return std::min(answer, cap);
    // Every pair not examined is at least `frontier` away, and answer > frontier: lfs >= cap.
    if (frontier >= cap) return cap;
    if (k == total) return std::min(std::isfinite(answer) ? answer : fallback_, cap);
  }
}

}  // namespace bitemesh
