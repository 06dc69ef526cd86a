// SPDX-License-Identifier: BSD-3-Clause
// Curves between corners, resampled by metric arc length (issue 10); see domain.hpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "bitemesh/core/domain/boundary_curves.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {
namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

// Metric length of segment p q, by Simpson's rule on sqrt(v^T M v), halving where it is long or
// varies: accurate to a few percent of a unit, which is all the piece count needs.
double metric_length(const MetricField& f, const Vec2& p, const Vec2& q, int depth = 0) {
  const Vec2 v = q - p;
  auto rho = [&](const Vec2& x) {
    const Metric m = f.at(x);
    if (!is_valid_metric(m)) validate_metric(m, {{}, 0, "metric on the boundary"});
    return std::sqrt(v.dot(m * v));
  };
  const double a = rho(p), b = rho(0.5 * (p + q)), c = rho(q);
  const double l = (a + 4 * b + c) / 6.0;
  if (depth < 12 && (l > 0.5 || std::max({a, b, c}) > 1.5 * std::min({a, b, c})))
    return metric_length(f, p, 0.5 * (p + q), depth + 1) + metric_length(f, 0.5 * (p + q), q, depth + 1);
  return l;
}

double distance_to_segment(const Vec2& x, const Vec2& a, const Vec2& b) {
  const Vec2 v = b - a;
  const double u = v.squaredNorm() > 0 ? std::clamp((x - a).dot(v) / v.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - a - u * v).norm();
}

// A run of boundary segments from corner to corner.
struct Chain {
  std::vector<std::uint32_t> vertices;  // first and last are corners (equal for a closed loop)
  int marker;
  std::vector<std::uint32_t> segments;  // the input segments from vertices[0] on
};

// The corners of the boundary (a turn sharper than the feature angle, a change of marker, a
// required vertex, a chain end, a junction, a loose vertex) and the chains between them; closed
// loops without a corner start at their lowest vertex, which becomes a corner.
std::vector<Chain> find_chains(const Domain& d, const CurveOptions& o, std::vector<bool>& corner) {
  const std::size_t nv = d.vertices.size(), ns = d.segments.size();
  std::vector<std::vector<std::uint32_t>> at(nv);
  for (std::uint32_t s = 0; s < ns; ++s) at[d.segments[s][0]].push_back(s), at[d.segments[s][1]].push_back(s);
  auto other = [&](std::uint32_t s, std::uint32_t v) { return d.segments[s][0] == v ? d.segments[s][1] : d.segments[s][0]; };
  auto marker = [&](std::uint32_t s) { return s < d.segment_markers.size() ? d.segment_markers[s] : 0; };
  corner.assign(nv, false);
  for (const std::uint32_t v : d.required_vertices)
    if (v < nv) corner[v] = true;
  const double cos_feature = std::cos(o.feature_angle);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (at[v].size() != 2) {
      corner[v] = true;  // a chain end, a junction, or a loose vertex
      continue;
    }
    if (marker(at[v][0]) != marker(at[v][1])) corner[v] = true;
    if (d.segment_required(at[v][0]) || d.segment_required(at[v][1])) corner[v] = true;  // a required segment: a chain of its own
    const Vec2 a = d.vertices[v] - d.vertices[other(at[v][0], v)], b = d.vertices[other(at[v][1], v)] - d.vertices[v];
    // The turn between the incoming and the outgoing direction.
    if (a.dot(b) < cos_feature * a.norm() * b.norm()) corner[v] = true;
  }
  std::vector<bool> used(ns, false);
  std::vector<Chain> chains;
  auto walk = [&](std::uint32_t start, std::uint32_t s0) {
    Chain c{{start}, marker(s0), {}};
    std::uint32_t s = s0, v = start;
    while (true) {
      used[s] = true;
      c.segments.push_back(s);
      v = other(s, v);
      c.vertices.push_back(v);
      if (corner[v] || v == start) break;
      s = at[v][0] == s ? at[v][1] : at[v][0];
      if (used[s]) break;
    }
    chains.push_back(std::move(c));
  };
  for (std::uint32_t v = 0; v < nv; ++v)
    if (corner[v])
      for (const std::uint32_t s : at[v])
        if (!used[s]) walk(v, s);
  for (std::uint32_t s = 0; s < ns; ++s)
    if (!used[s]) {
      const std::uint32_t start = std::min(d.segments[s][0], d.segments[s][1]);
      corner[start] = true;
      walk(start, s);
    }
  return chains;
}

// A chain parametrized by metric arc length.
class ChainCurve {
 public:
  ChainCurve(const Domain& d, const Chain& c, const MetricField& metric) : d_(d), c_(c), k_(c.vertices.size() - 1) {
    lam_.assign(k_ + 1, 0.0);
    for (std::size_t i = 0; i < k_; ++i)
      lam_[i + 1] = lam_[i] + metric_length(metric, d.vertices[c.vertices[i]], d.vertices[c.vertices[i + 1]]);
  }
  std::size_t segments() const { return k_; }
  double length() const { return lam_[k_]; }
  double at_vertex(std::size_t j) const { return lam_[j]; }
  const Vec2& vertex(std::size_t j) const { return d_.vertices[c_.vertices[j]]; }
  // The point at arc length l, on the input polyline.
  Vec2 point_at(double l) const {
    const std::size_t j = std::min<std::size_t>(k_ - 1, first_after(l) - 1);
    const double f = lam_[j + 1] > lam_[j] ? std::clamp((l - lam_[j]) / (lam_[j + 1] - lam_[j]), 0.0, 1.0) : 0.0;
    const Vec2 &a = vertex(j), &b = vertex(j + 1);
    return f >= 1.0 ? b : a + f * (b - a);
  }
  // The first input vertex strictly after arc length l (lam is sorted).
  std::size_t first_after(double l) const {
    return static_cast<std::size_t>(std::upper_bound(lam_.begin(), lam_.end(), l) - lam_.begin());
  }

 private:
  const Domain& d_;
  const Chain& c_;
  std::size_t k_;
  std::vector<double> lam_;  // metric arc length at each input vertex
};

// The arc lengths of the new points of a chain (its two corners included): n pieces of about the
// boundary length (the count nearest in ratio, as edge protection does), each chord split at its
// middle while an input vertex between its ends strays further than the tolerance. Empty when the
// metric asks for as many points as the polyline has, or more (Hausdorff splits only add): the
// chain is then kept. Deciding before the points are made also keeps an impossible size request
// from allocating them: edge protection then refuses it with its own budget.
std::vector<double> chord_params(const ChainCurve& curve, bool closed, const CurveOptions& o, CurveReport& rep) {
  const std::size_t k = curve.segments();
  const double x = curve.length() / o.boundary_length;
  auto n = static_cast<std::size_t>(std::floor(x));
  if (n == 0 || x * x > static_cast<double>(n) * static_cast<double>(n + 1)) ++n;
  if (closed) n = std::max<std::size_t>(n, 3);  // a closed curve stays a polygon
  if (n >= k) return {};
  std::vector<double> done{0.0};
  for (std::size_t i = 1; i <= n; ++i) {
    std::vector<std::pair<double, int>> stack{{curve.length() * static_cast<double>(i) / static_cast<double>(n), 0}};
    while (!stack.empty()) {
      const auto [l1, depth] = stack.back();
      const double l0 = done.back();
      const Vec2 a = curve.point_at(l0), b = curve.point_at(l1);
      double worst = 0.0;
      for (std::size_t j = curve.first_after(l0); j <= k && curve.at_vertex(j) < l1; ++j)
        worst = std::max(worst, distance_to_segment(curve.vertex(j), a, b));
      if (worst > rep.hausdorff && depth < 30) {
        stack.push_back({0.5 * (l0 + l1), depth + 1});
        ++rep.hausdorff_splits;
      } else {
        done.push_back(l1);
        stack.pop_back();
      }
    }
  }
  if (done.size() - 1 >= k) return {};
  return done;
}

// What each chord changes, measured against the piece of polyline it replaces: the Hausdorff
// distance both ways (the piece's vertices to the chord; 9 points of the chord to the piece) and
// the area between them (the shoelace of the piece closed by the chord).
void measure_chords(const ChainCurve& curve, const std::vector<double>& done, CurveReport& rep) {
  std::vector<Vec2> piece;
  for (std::size_t i = 1; i < done.size(); ++i) {
    piece.assign(1, curve.point_at(done[i - 1]));
    for (std::size_t j = curve.first_after(done[i - 1]); j <= curve.segments() && curve.at_vertex(j) < done[i]; ++j)
      piece.push_back(curve.vertex(j));
    piece.push_back(curve.point_at(done[i]));
    const Vec2 a = piece.front(), b = piece.back();
    double area = 0.0;
    for (std::size_t j = 0; j < piece.size(); ++j) {
      const Vec2 &p = piece[j], &q = piece[(j + 1) % piece.size()];
      area += p.x() * q.y() - p.y() * q.x();
      rep.max_distance = std::max(rep.max_distance, distance_to_segment(p, a, b));
    }
    rep.area_change += 0.5 * std::abs(area);
    for (int t = 1; t < 10; ++t) {
      const Vec2 y = a + (t / 10.0) * (b - a);
      double near = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j + 1 < piece.size(); ++j) near = std::min(near, distance_to_segment(y, piece[j], piece[j + 1]));
      rep.max_distance = std::max(rep.max_distance, near);
    }
  }
}

// Appends a kept chain to `out` as it is (its vertices lie on the true curve; edge protection then
// adds points between them, and those can be smoothed and split, chord vertices cannot). Its
// segments are still one curve for the lfs (lfs.hpp): the lfs of a circle given as a polygon
// whose vertices the metric keeps is the circle's, not its facets' (issue 22).
void append_kept(const Domain& d, const Chain& c, std::uint32_t chain_id, const std::vector<std::uint32_t>& map,
                 Domain& out) {
  std::uint32_t prev = map[c.vertices.front()];
  const std::size_t k = c.vertices.size() - 1;
  for (std::size_t j = 1; j <= k; ++j) {
    const std::uint32_t v = c.vertices[j];
    std::uint32_t id = map[v];
    if (j < k) {
      id = static_cast<std::uint32_t>(out.vertices.size());
      out.vertices.push_back(d.vertices[v]);
      out.vertex_markers.push_back(v < d.vertex_markers.size() ? d.vertex_markers[v] : 0);
    }
    out.segments.push_back({prev, id});
    out.segment_markers.push_back(c.marker);
    out.segment_curves.push_back(chain_id);
    prev = id;
  }
}

// Appends the chords of a resampled chain (curve id `chain_id`) and their new vertices to `out`.
void append_chords(const ChainCurve& curve, const Chain& c, std::uint32_t chain_id, const std::vector<double>& done,
                   const std::vector<std::uint32_t>& map, const CurveOptions& o, Domain& out) {
  std::uint32_t prev = map[c.vertices.front()];
  for (std::size_t i = 1; i < done.size(); ++i) {
    std::uint32_t id;
    if (i + 1 == done.size()) {
      id = map[c.vertices.back()];
    } else {
      id = static_cast<std::uint32_t>(out.vertices.size());
      out.vertices.push_back(curve.point_at(done[i]));
      out.vertex_markers.push_back(c.marker);
    }
    if (id != prev) {
      out.segments.push_back({prev, id});
      out.segment_markers.push_back(c.marker);
      out.segment_curves.push_back(chain_id);
      // A chord the tolerance made shorter than the metric asks: its length becomes a size at both
      // ends, so that the control spacing, and edge protection in it, keeps it.
      if (done[i] - done[i - 1] < o.boundary_length / std::sqrt(2.0)) {
        const double e = (out.vertices[id] - out.vertices[prev]).norm();
        for (const std::uint32_t w : {prev, id}) out.size_points.push_back({out.vertices[w], e});
      }
    }
    prev = id;
  }
}

}  // namespace

CurveReport resample_curves(Domain& d, const MetricField& metric, const CurveOptions& o) {
  if (!(o.feature_angle >= 0.0) || !(o.boundary_length > 0.0) || !std::isfinite(o.hausdorff))
    throw InvalidInput("curve options: the feature angle must be >= 0 and the boundary length > 0", {{}, 0, "curve options"});
  CurveReport rep;
  const std::size_t nv = d.vertices.size(), ns = d.segments.size();
  rep.input_vertices = nv;
  if (nv == 0 || ns == 0) return rep;
  Vec2 lo = d.vertices[0], hi = lo;
  for (const Vec2& v : d.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  rep.hausdorff = o.hausdorff > 0 ? o.hausdorff : 1e-3 * (hi - lo).norm();
  std::vector<bool> corner;
  const std::vector<Chain> chains = find_chains(d, o, corner);
  rep.curves = chains.size();

  // New vertices: the corners, then the resampled points of each chain.
  Domain out = empty_like(d);
  std::vector<std::uint32_t> map(nv, kNone);
  for (std::uint32_t v = 0; v < nv; ++v)
    if (corner[v]) {
      map[v] = static_cast<std::uint32_t>(out.vertices.size());
      out.vertices.push_back(d.vertices[v]);
      out.vertex_markers.push_back(v < d.vertex_markers.size() ? d.vertex_markers[v] : 0);
      ++rep.corners;
    }
  for (const std::uint32_t v : d.required_vertices)
    if (v < nv) out.required_vertices.push_back(map[v]);
  for (std::size_t chain_id = 0; chain_id < chains.size(); ++chain_id) {
    const Chain& c = chains[chain_id];
    const bool required = c.segments.size() == 1 && d.segment_required(c.segments[0]);
    if (!d.required_segments.empty()) out.required_segments.resize(out.segments.size(), 0);
    const ChainCurve curve(d, c, metric);
    const std::vector<double> done = required ? std::vector<double>{} : chord_params(curve, c.vertices.front() == c.vertices.back(), o, rep);
    if (done.empty()) {
      ++rep.kept_curves;
      append_kept(d, c, static_cast<std::uint32_t>(chain_id), map, out);
      if (required) out.required_segments.push_back(1);
      continue;
    }
    measure_chords(curve, done, rep);
    append_chords(curve, c, static_cast<std::uint32_t>(chain_id), done, map, o, out);
  }
  if (!d.required_segments.empty()) out.required_segments.resize(out.segments.size(), 0);

  if (rep.kept_curves == chains.size()) {
    // Nothing to resample: leave the domain as given (same numbering), its chains named as curves.
    rep.output_vertices = nv;
    d.segment_curves.assign(ns, Domain::kNoCurve);
    for (std::size_t chain_id = 0; chain_id < chains.size(); ++chain_id)
      for (const std::uint32_t s : chains[chain_id].segments) d.segment_curves[s] = static_cast<std::uint32_t>(chain_id);
    return rep;
  }
  rep.output_vertices = out.vertices.size();
  try {
    validate_domain(out);
  } catch (const InvalidDomain& e) {
    rep.output_vertices = nv;
    rep.refused = e.what();
    return rep;  // chords of close curves cross: keep the input
  }
  d = std::move(out);
  rep.applied = true;
  return rep;
}

}  // namespace bitemesh
