// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/quality/quality.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/algebra/metric_distance.hpp"
#include "bitemesh/core/storage.hpp"

namespace bitemesh {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

double triangle_quality(const Vec2& a, const Vec2& b, const Vec2& c, const Metric& m) noexcept {
  const Vec2 e1 = b - a, e2 = c - b, e3 = a - c;
  const double area = 0.5 * cross(e1, c - a) * std::sqrt(metric_det(m));
  const double l2 = e1.dot(m * e1) + e2.dot(m * e2) + e3.dot(m * e3);
  return l2 > 0.0 ? 4.0 * std::sqrt(3.0) * area / l2 : 0.0;
}

Metric unit_metric_of_triangle(const Vec2& a, const Vec2& b, const Vec2& c) noexcept {
  // e^T M e = m11 ex^2 + 2 m12 ex ey + m22 ey^2 = 1 for the three edges: a 3 x 3 system, solved
  // by Cramer's rule (its determinant is a multiple of the squared area cubed, so it vanishes only
  // for a flat triangle).
  const Vec2 e[3] = {b - a, c - b, a - c};
  double r[3][3];
  for (int i = 0; i < 3; ++i) r[i][0] = e[i].x() * e[i].x(), r[i][1] = 2.0 * e[i].x() * e[i].y(), r[i][2] = e[i].y() * e[i].y();
  auto det3 = [](const double (&m)[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  const double d = det3(r);
  double x[3];
  for (int k = 0; k < 3; ++k) {
    double rk[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rk[i][j] = j == k ? 1.0 : r[i][j];
    x[k] = det3(rk) / d;
  }
  Metric out;
  out << x[0], x[1], x[1], x[2];
  return out;
}

EdgeStars::EdgeStars(std::size_t vertex_count, std::span<const std::array<std::uint32_t, 3>> t2v,
                     const Executor* executor, bool count_uses)
    : offset_(vertex_count + 1, 0), count_(vertex_count, 0), larger_(3 * t2v.size()) {
  if (count_uses) uses_.resize(larger_.size());
  // A counting sort of the 3 T directed sides by their smaller end, then each vertex's few larger
  // ends sorted and deduplicated in place (chunks of vertices). The counting runs over the two
  // halves of the triangles, each with counts of its own that then become its write cursors (the
  // second half writes after the first in each vertex's range), so both passes over the sides run
  // on the executor; each vertex's list is sorted at the end, so it is the same whatever ran them.
  // The first half counts in count_, whose final values come last: 4 bytes per vertex more than
  // a serial sort. (Serial, the two passes were 0.035 s of the 1e6-triangle square's 0.18 s of
  // quality on 2 threads. Relaxed atomic counts were slower: 0.045 -> 0.077 s on 1 thread.)
  const std::size_t half = std::max<std::size_t>(chunk_count(t2v.size(), 2), 1);
  constexpr std::size_t kVertexChunk = 16384;
  std::vector<std::uint32_t> second;
  auto counts = [&](std::size_t c) -> std::vector<std::uint32_t>& { return c == 0 ? count_ : second; };
  for_chunks(executor, t2v.size(), half, [&](std::size_t c, std::size_t b, std::size_t e) {
    std::vector<std::uint32_t>& n = counts(c);
    n.assign(vertex_count, 0);
    for (std::size_t k = b; k < e; ++k)
      for (std::size_t i = 0; i < 3; ++i) ++n[std::min(t2v[k][i], t2v[k][(i + 1) % 3])];
  });
  second.resize(vertex_count, 0);  // empty when there is one chunk
  for (std::size_t x = 0; x < vertex_count; ++x) offset_[x + 1] = offset_[x] + count_[x] + second[x];
  for_chunks(executor, vertex_count, kVertexChunk, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t x = b; x < e; ++x) {
      second[x] = offset_[x] + count_[x];
      count_[x] = offset_[x];
    }
  });
  for_chunks(executor, t2v.size(), half, [&](std::size_t c, std::size_t b, std::size_t e) {
    std::vector<std::uint32_t>& at = counts(c);
    for (std::size_t k = b; k < e; ++k)
      for (std::size_t i = 0; i < 3; ++i) {
        const std::uint32_t x = t2v[k][i], y = t2v[k][(i + 1) % 3];
        larger_[at[std::min(x, y)]++] = std::max(x, y);
      }
  });
  release_storage(second);
  for_chunks(executor, vertex_count, kVertexChunk, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t x = b; x < e; ++x) {
      const auto first = larger_.begin() + offset_[x], last = larger_.begin() + offset_[x + 1];
      std::sort(first, last);
      if (uses_.empty()) {
        count_[x] = static_cast<std::uint32_t>(std::unique(first, last) - first);
        continue;
      }
      std::uint32_t kept = 0;  // std::unique, counting each run
      for (auto i = first; i != last;) {
        auto j = i + 1;
        while (j != last && *j == *i) ++j;
        first[kept] = *i;
        uses_[offset_[x] + kept++] = static_cast<std::uint8_t>(std::min<std::ptrdiff_t>(j - i, 255));
        i = j;
      }
      count_[x] = kept;
    }
  });
}

std::vector<std::array<std::uint32_t, 2>> unique_edges(std::size_t vertex_count,
                                                       std::span<const std::array<std::uint32_t, 3>> t2v) {
  const EdgeStars stars(vertex_count, t2v);
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (std::size_t x = 0; x < vertex_count; ++x)
    for (const std::uint32_t y : stars.larger(x)) edges.push_back({static_cast<std::uint32_t>(x), y});
  return edges;
}

namespace {

// The smallest of many metric angles, given as metric_angle_coordinates(), with an atan2 only for
// those that may be smaller than the smallest so far: an angle whose cross product with it shows
// it larger by more than rounding (1e-14 relative) is passed over. The result is the minimum of
// the atan2 of every one, to the bit. (Three atan2 per triangle were 15 % of the report.)
struct SmallestAngle {
  double y = 0.0, x = -1.0, angle = M_PI;  // the angle pi, larger than any but its equal
  void offer(const std::array<double, 2>& yx) {
    const double a = x * yx[0], b = y * yx[1];  // angle(yx) > angle(y, x) iff a - b > 0
    if (a - b > 1e-14 * (std::abs(a) + std::abs(b))) return;
    const double t = std::atan2(yx[0], yx[1]);
    if (t < angle) y = yx[0], x = yx[1], angle = t;
  }
};

}  // namespace

double nonconformity(const Vec2& a, const Vec2& b, const Vec2& c, const Metric& m_centre) noexcept {
  return f_distance(unit_metric_of_triangle(a, b, c), m_centre) / f_norm(m_centre);
}

void QualityTally::add_edge(double l) noexcept {
  ++edges;
  length_sum.add(l);
  efficiency_sum.add(l < 1.0 ? l - 1.0 : 1.0 / l - 1.0);
  edges_in_range += (l >= 1.0 / std::sqrt(2.0) && l <= std::sqrt(2.0));
  length_min = std::min(length_min, l);
  length_max = std::max(length_max, l);
  for (std::size_t k = 0; k + 1 < QualityReport::kLengthBins.size(); ++k)
    if (l < QualityReport::kLengthBins[k + 1]) {
      ++length_histogram[k];
      break;
    }
}

void QualityTally::remove_duplicate_edge(double l) noexcept {
  --edges;
  length_sum.add(-l);
  efficiency_sum.add(-(l < 1.0 ? l - 1.0 : 1.0 / l - 1.0));
  edges_in_range -= (l >= 1.0 / std::sqrt(2.0) && l <= std::sqrt(2.0));
  for (std::size_t k = 0; k + 1 < QualityReport::kLengthBins.size(); ++k)
    if (l < QualityReport::kLengthBins[k + 1]) {
      --length_histogram[k];
      break;
    }
}

void QualityTally::add(const QualityTally& o) noexcept {
  vertices += o.vertices;
  triangles += o.triangles;
  edges += o.edges;
  edges_in_range += o.edges_in_range;
  bad_triangles += o.bad_triangles;
  length_sum.add(o.length_sum);
  efficiency_sum.add(o.efficiency_sum);
  q_sum.add(o.q_sum);
  nonconformity_sum.add(o.nonconformity_sum);
  ideal_sum.add(o.ideal_sum);
  length_min = std::min(length_min, o.length_min);
  length_max = std::max(length_max, o.length_max);
  q_min = std::min(q_min, o.q_min);
  q_max = std::max(q_max, o.q_max);
  min_angle_deg = std::min(min_angle_deg, o.min_angle_deg);
  nonconformity_max = std::max(nonconformity_max, o.nonconformity_max);
  for (std::size_t k = 0; k < q_histogram.size(); ++k) q_histogram[k] += o.q_histogram[k];
  for (std::size_t k = 0; k < length_histogram.size(); ++k) length_histogram[k] += o.length_histogram[k];
}

void QualityTally::summarise(QualityReport& r) const {
  r.vertices = vertices;
  r.triangles = triangles;
  r.edges = edges;
  r.length_min = edges > 0 ? length_min : 0.0;
  r.length_max = length_max;
  r.ideal_triangles = ideal_sum.value();
  r.min_angle_deg = min_angle_deg;
  r.nonconformity_max = nonconformity_max;
  for (std::size_t k = 0; k < q_histogram.size(); ++k) r.q_histogram[k] = q_histogram[k];
  for (std::size_t k = 0; k < length_histogram.size(); ++k) r.length_histogram[k] = length_histogram[k];
  if (edges > 0) {
    const double n = static_cast<double>(edges);
    r.length_mean = length_sum.value() / n;
    r.edges_in_range = static_cast<double>(edges_in_range) / n;
    r.efficiency_index = std::exp(efficiency_sum.value() / n);
  }
  r.q_min = triangles > 0 ? q_min : 0.0;
  r.q_max = triangles > 0 ? q_max : 0.0;
  if (triangles > 0) {
    const double n = static_cast<double>(triangles);
    r.q_mean = q_sum.value() / n;
    r.bad_triangles = static_cast<double>(bad_triangles) / n;
    r.nonconformity_mean = nonconformity_sum.value() / n;
  }
}

namespace {
constexpr std::size_t kChunk = 16384;       // triangles or vertices per task
constexpr std::size_t kVertexChunk = 8192;  // vertices per task of the edge pass: about 24k edges
}  // namespace

std::vector<Metric> metrics_at(const MetricField& field, std::span<const Vec2> v, const Executor* executor) {
  std::vector<Metric> out(v.size());
  for_chunks(executor, v.size(), kChunk, [&](std::size_t, std::size_t b, std::size_t e) {
    field.at_many(v.subspan(b, e - b), std::span<Metric>(out).subspan(b, e - b));
  });
  return out;
}

QualityTally tally_edges(std::span<const Vec2> v, std::span<const std::array<std::uint32_t, 3>> t2v,
                         std::span<const Metric> vm, const Executor* executor, std::span<const std::uint64_t> ids,
                         std::vector<OpenEdge>* open) {
  // The edges are visited from their smaller end (EdgeStars), never stored: at 1e6 triangles a
  // stored edge list with its lengths was 24 bytes per triangle of the peak (docs/memory.md).
  const EdgeStars stars(v.size(), t2v, executor, open != nullptr);
  std::vector<QualityTally> part(chunk_count(v.size(), kVertexChunk));
  std::vector<std::vector<OpenEdge>> opened(open ? part.size() : 0);
  for_chunks(executor, v.size(), kVertexChunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    QualityTally& p = part[c];
    for (std::size_t x = b; x < e; ++x) {
      const std::span<const std::uint32_t> larger = stars.larger(x);
      for (std::size_t k = 0; k < larger.size(); ++k) {
        const std::uint32_t y = larger[k];
        const std::uint64_t ix = ids.empty() ? x : ids[x], iy = ids.empty() ? y : ids[y];
        const double l = ix < iy ? edge_length(v[x], vm[x], v[y], vm[y]) : edge_length(v[y], vm[y], v[x], vm[x]);
        p.add_edge(l);
        if (open && stars.uses(x)[k] == 1) opened[c].push_back({std::min(ix, iy), std::max(ix, iy), l});
      }
    }
  });
  QualityTally t;
  for (const QualityTally& p : part) t.add(p);
  if (open)
    for (const std::vector<OpenEdge>& o : opened) open->insert(open->end(), o.begin(), o.end());
  return t;
}

QualityTally tally_triangles(std::span<const Vec2> v, std::span<const std::array<std::uint32_t, 3>> t2v,
                             const MetricField& field, std::span<const Metric> vm, std::span<double> q_out,
                             std::span<double> nc_out, const Executor* executor) {
  const bool keep = !q_out.empty();
  if ((keep && q_out.size() != t2v.size()) || nc_out.size() != q_out.size())
    throw InvalidInput("quality: per-triangle arrays of " + std::to_string(q_out.size()) + " and " +
                           std::to_string(nc_out.size()) + " for " + std::to_string(t2v.size()) + " triangles",
                       {{}, 0, "tally_triangles"});
  std::vector<QualityTally> part(chunk_count(t2v.size(), kChunk));
  for_chunks(executor, t2v.size(), kChunk, [&](std::size_t ci, std::size_t b, std::size_t e) {
    QualityTally& p = part[ci];
    p.triangles = e - b;
    SmallestAngle smallest;
    // The metric at the centroids, a batch at a time: a background field then starts each point's
    // location from the last one's triangle (the spacing's at_many()).
    constexpr std::size_t kBatch = 256;
    std::array<Vec2, kBatch> centres;
    std::array<Metric, kBatch> at_centre;
    for (std::size_t k = b; k < e; ++k) {
      const std::size_t slot = (k - b) % kBatch;
      if (slot == 0) {
        const std::size_t n = std::min(kBatch, e - k);
        for (std::size_t j = 0; j < n; ++j) {
          const auto& t = t2v[k + j];
          centres[j] = (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
        }
        field.at_many(std::span<const Vec2>(centres.data(), n), std::span<Metric>(at_centre.data(), n));
      }
      const auto& t = t2v[k];
      const Vec2 &a = v[t[0]], &bb = v[t[1]], &c = v[t[2]];
      const Metric avg = (vm[t[0]] + vm[t[1]] + vm[t[2]]) / 3.0;
      const double q = triangle_quality(a, bb, c, avg);
      if (keep) q_out[k] = q;
      p.q_sum.add(q);
      p.bad_triangles += q < 0.5;
      p.q_min = std::min(p.q_min, q);
      p.q_max = std::max(p.q_max, q);
      ++p.q_histogram[static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor(q * 10.0)), 0, 9))];
      for (const auto& yx : {metric_angle_coordinates(a, bb, c, vm[t[0]]), metric_angle_coordinates(bb, c, a, vm[t[1]]),
                             metric_angle_coordinates(c, a, bb, vm[t[2]])})
        smallest.offer(yx);
      const Metric& mc = at_centre[slot];
      const double nc = std::abs(cross(bb - a, c - a)) > 0 ? nonconformity(a, bb, c, mc) : std::numeric_limits<double>::infinity();
      if (keep) nc_out[k] = nc;
      p.nonconformity_sum.add(nc);
      p.nonconformity_max = std::max(p.nonconformity_max, nc);
      p.ideal_sum.add(0.5 * std::abs(cross(bb - a, c - a)) * std::sqrt(metric_det(mc)) / (std::sqrt(3.0) / 4.0));
    }
    p.min_angle_deg = std::min(p.min_angle_deg, smallest.angle * 180.0 / M_PI);
  });
  QualityTally t;
  t.vertices = v.size();
  for (const QualityTally& p : part) t.add(p);
  return t;
}

QualityReport measure_quality(std::span<const Vec2> v, std::span<const std::array<std::uint32_t, 3>> t2v,
                              const MetricField& field, const Executor* executor, std::span<const Metric> given) {
  if (!given.empty() && given.size() != v.size())
    throw InvalidInput("quality: " + std::to_string(given.size()) + " vertex metrics for " + std::to_string(v.size()) +
                           " vertices",
                       {{}, 0, "measure_quality"});
  // The metric at each vertex: the caller's, or evaluated here (0.15 s of the 1e6-triangle square's
  // 0.65 s of quality on 1 thread, before Def 4.12's closed form for isotropic metrics).
  std::vector<Metric> evaluated;
  if (given.empty()) evaluated = metrics_at(field, v, executor);
  const std::span<const Metric> vm = given.empty() ? std::span<const Metric>(evaluated) : given;
  // The edge pass's stars (12 bytes per triangle) are freed before the per-triangle arrays are
  // allocated.
  QualityTally tally = tally_edges(v, t2v, vm, executor);
  QualityReport r;
  r.quality.resize(t2v.size());
  r.nonconformity.resize(t2v.size());
  tally.add(tally_triangles(v, t2v, field, vm, r.quality, r.nonconformity, executor));
  tally.summarise(r);
  return r;
}

std::string QualityReport::text() const {
  char buf[512];
  std::string s;
  std::snprintf(buf, sizeof buf, "mesh         %zu vertices, %zu triangles (ideal %.0f: ratio %.3f)\n", vertices, triangles,
                ideal_triangles, ideal_triangles > 0 ? static_cast<double>(triangles) / ideal_triangles : 0.0);
  s += buf;
  std::snprintf(buf, sizeof buf, "edges        %zu, metric length min %.3f mean %.3f max %.3f; in [1/sqrt2, sqrt2]: %.1f%%\n",
                edges, length_min, length_mean, length_max, 100.0 * edges_in_range);
  s += buf;
  std::snprintf(buf, sizeof buf, "quality Q    min %.3f mean %.3f max %.3f; Q < 0.5: %.2f%%; smallest metric angle %.1f deg\n",
                q_min, q_mean, q_max, 100.0 * bad_triangles, min_angle_deg);
  s += buf;
  std::snprintf(buf, sizeof buf, "conformity   nonconformity mean %.3f max %.3f; efficiency index %.3f\n", nonconformity_mean,
                nonconformity_max, efficiency_index);
  s += buf;
  s += "Q histogram ";
  for (int k = 9; k >= 0; --k) {
    std::snprintf(buf, sizeof buf, " [%.1f,%.1f):%zu", k / 10.0, (k + 1) / 10.0, q_histogram[static_cast<std::size_t>(k)]);
    s += buf;
  }
  s += "\nL histogram ";
  for (std::size_t k = 0; k + 1 < kLengthBins.size(); ++k) {
    if (k + 2 == kLengthBins.size())
      std::snprintf(buf, sizeof buf, " [%.2f,inf):%zu", kLengthBins[k], length_histogram[k]);
    else
      std::snprintf(buf, sizeof buf, " [%.2f,%.2f):%zu", kLengthBins[k], kLengthBins[k + 1], length_histogram[k]);
    s += buf;
  }
  s += "\n";
  return s;
}

}  // namespace bitemesh
