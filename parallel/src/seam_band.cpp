// SPDX-License-Identifier: BSD-3-Clause
// The stitch's band, pair by pair (seam_band.hpp).
#include "seam_band.hpp"

#include <algorithm>
#include <map>
#include <string>
#include <unordered_map>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/triangulation/smoothing.hpp"

namespace bitemesh::parallel {
namespace {

constexpr std::uint32_t kNone = Triangulation::kNone;
constexpr std::uint32_t kUnset = 0xfffffffdu;  // a star with no triangle seen yet

// Labels united: the same label stays, two different ones are several.
std::uint32_t unite(std::uint32_t a, std::uint32_t b) {
  if (a == kUnset) return b;
  if (b == kUnset) return a;
  return a == b ? a : kManyPairs;
}

}  // namespace

std::vector<SeamPair> seam_pairs(const Partition& part, const Packing& guard) {
  const std::size_t ns = part.domain.segments.size();
  std::vector<std::array<std::uint32_t, 2>> sides(ns, {kNone, kNone});
  for (std::uint32_t p = 0; p < part.parts.size(); ++p)
    for (const std::uint32_t s : part.parts[p].segments) {
      if (!part.seam[s]) continue;
      auto& sd = sides[s];
      if (sd[0] == kNone) sd[0] = p;
      else if (sd[1] == kNone) sd[1] = p;
      else throw InternalError("parallel stitch: seam " + std::to_string(s) + " bounds more than two subregions");
    }
  std::map<std::pair<std::uint32_t, std::uint32_t>, SeamPair> by_parts;
  for (std::size_t s = 0; s < ns; ++s) {
    if (!part.seam[s]) continue;
    const auto [p, q] = sides[s];
    if (q == kNone) throw InternalError("parallel stitch: seam " + std::to_string(s) + " bounds fewer than two subregions");
    SeamPair& sp = by_parts[std::minmax(p, q)];
    sp.a = std::min(p, q);
    sp.b = std::max(p, q);
    const std::uint32_t first = guard.chain_offsets[s], last = guard.chain_offsets[s + 1];
    for (std::uint32_t c = first + 1; c + 1 < last; ++c) sp.points.push_back(guard.chain_points[c]);
    for (std::uint32_t c = first; c + 1 < last; ++c) sp.edges.push_back(edge_key(guard.chain_points[c], guard.chain_points[c + 1]));
  }
  std::vector<SeamPair> out;
  out.reserve(by_parts.size());
  for (auto& [key, sp] : by_parts) {
    std::sort(sp.edges.begin(), sp.edges.end());
    out.push_back(std::move(sp));
  }
  return out;
}

SideLabels label_side(std::span<const std::array<std::uint32_t, 3>> t2v, const std::vector<SeamPair>& pairs,
                      std::span<const std::uint32_t> pairs_here, std::uint32_t own_begin, std::uint32_t own_end) {
  // The side's vertices, numbered densely: its own by their offset in their range (no lookup for
  // most), the protection points it uses after them, in order of first use.
  const std::uint32_t own = own_end - own_begin;
  std::unordered_map<std::uint32_t, std::uint32_t> dense;  // protection point -> local
  std::vector<std::uint32_t> id(own);
  for (std::uint32_t i = 0; i < own; ++i) id[i] = own_begin + i;
  auto local_of = [&](std::uint32_t v) {
    if (v >= own_begin && v < own_end) return v - own_begin;
    const auto [it, added] = dense.try_emplace(v, static_cast<std::uint32_t>(id.size()));
    if (added) id.push_back(v);
    return it->second;
  };
  std::vector<std::array<std::uint32_t, 3>> local(t2v.size());
  for (std::size_t t = 0; t < t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) local[t][i] = local_of(t2v[t][i]);
  const std::size_t n = id.size();
  std::vector<std::uint8_t> level(n, 0);
  std::vector<std::uint32_t> label(n, kNoPair), pending(n, kUnset);
  for (const std::uint32_t q : pairs_here)
    for (const std::uint32_t v : pairs[q].points) {
      const auto it = dense.find(v);  // seam points are protection points
      if (it == dense.end()) continue;  // a seam point on no triangle of this side (none so far)
      level[it->second] = 1;
      label[it->second] = unite(label[it->second] == kNoPair ? kUnset : label[it->second], q);
    }
  // Two rings: each scan reads the labels of the level just reached as they were before it.
  std::vector<std::uint32_t> touched;
  for (std::uint8_t at = 1; at <= 2; ++at) {
    touched.clear();
    for (const auto& tv : local) {
      std::uint32_t lab = kUnset;
      for (const std::uint32_t w : tv)
        if (level[w] == at) lab = unite(lab, label[w]);
      if (lab == kUnset) continue;
      for (const std::uint32_t w : tv) {
        if (pending[w] == kUnset) touched.push_back(w);
        pending[w] = unite(pending[w], lab);
      }
    }
    for (const std::uint32_t w : touched) {
      if (level[w] == 0) {
        level[w] = static_cast<std::uint8_t>(at + 1);
        label[w] = pending[w];
      } else {
        label[w] = unite(label[w], pending[w]);
      }
      pending[w] = kUnset;
    }
  }
  SideLabels out;
  out.triangle.assign(local.size(), kNoPair);
  std::vector<std::uint32_t> star(n, kUnset);
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t t = 0; t < local.size(); ++t) {
    std::uint32_t lab = kUnset;
    for (const std::uint32_t w : local[t])
      if (level[w]) lab = unite(lab, label[w]);
    out.triangle[t] = lab == kUnset ? kNoPair : lab;
    for (const std::uint32_t w : local[t]) star[w] = unite(star[w], out.triangle[t]);
    if (lab != kUnset)
      for (const std::uint32_t w : local[t]) seen[w] = 1;
  }
  for (std::uint32_t w = 0; w < n; ++w)
    if (seen[w]) out.star.push_back({id[w], star[w]});
  std::sort(out.star.begin(), out.star.end());
  return out;
}

PairBand join_sides(const BandSide& a, const BandSide& b, const SeamPair& pair) {
  PairBand band;
  const std::size_t na = a.triangles.size();
  band.triangles = a.triangles;
  band.triangles.insert(band.triangles.end(), b.triangles.begin(), b.triangles.end());
  if (!std::is_sorted(band.triangles.begin(), band.triangles.end()))
    throw InternalError("parallel stitch: a pair's sides out of order");
  band.t2v = a.t2v;
  band.t2v.insert(band.t2v.end(), b.t2v.begin(), b.t2v.end());
  band.t2c = a.t2c;
  band.t2c.insert(band.t2c.end(), b.t2c.begin(), b.t2c.end());
  const std::size_t nt = band.triangles.size();
  band.t2t.assign(nt, {kNone, kNone, kNone});
  // Seam sides (kNone, on one of the pair's seam edges) of a, by edge, to be met from b.
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, int>> seam_side;
  for (std::size_t t = 0; t < nt; ++t) {
    const bool in_a = t < na;
    const auto& nb = in_a ? a.t2t[t] : b.t2t[t - na];
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t u = nb[i];
      if (u != kNone) {
        const auto it = std::lower_bound(band.triangles.begin(), band.triangles.end(), u);
        if (it != band.triangles.end() && *it == u) band.t2t[t][i] = static_cast<std::uint32_t>(it - band.triangles.begin());
        continue;
      }
      const std::uint64_t key = edge_key(band.t2v[t][(i + 1) % 3], band.t2v[t][(i + 2) % 3]);
      if (!std::binary_search(pair.edges.begin(), pair.edges.end(), key)) continue;
      if (in_a) {
        seam_side.emplace(key, std::make_pair(static_cast<std::uint32_t>(t), i));
      } else if (const auto it = seam_side.find(key); it != seam_side.end()) {
        band.t2t[t][i] = it->second.first;
        band.t2t[it->second.first][it->second.second] = static_cast<std::uint32_t>(t);
      }
    }
  }
  // Vertices in order of first use; movable where every side that holds one says so.
  std::unordered_map<std::uint32_t, std::uint32_t> seen;
  for (const auto& tv : band.t2v)
    for (const std::uint32_t v : tv)
      if (seen.try_emplace(v, static_cast<std::uint32_t>(band.vertices.size())).second) band.vertices.push_back(v);
  const std::size_t nv = band.vertices.size();
  band.x.resize(nv);
  band.metrics.resize(nv);
  band.kind.resize(nv);
  band.entity.resize(nv);
  band.movable.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const std::uint32_t v = band.vertices[i];
    bool movable = true, found = false;
    for (const BandSide* side : {&a, &b}) {
      const auto it = std::lower_bound(side->vertices.begin(), side->vertices.end(), v);
      if (it == side->vertices.end() || *it != v) continue;
      const std::size_t j = static_cast<std::size_t>(it - side->vertices.begin());
      if (!found) {
        band.x[i] = side->x[j];
        band.metrics[i] = side->metrics[j];
        band.kind[i] = side->kind[j];
        band.entity[i] = side->entity[j];
      }
      found = true;
      movable = movable && side->movable[j];
    }
    band.movable[i] = movable;
  }
  return band;
}

PairReport stitch_pair(PairBand& band, const SeamPair& pair, const MetricField& spacing, const TriangulateOptions& options) {
  const std::size_t nt = band.triangles.size();
  ConstrainedTriangulation ct;
  // Local vertex numbering: band.vertices' order.
  std::unordered_map<std::uint32_t, std::uint32_t> local;
  for (std::uint32_t i = 0; i < band.vertices.size(); ++i) local.emplace(band.vertices[i], i);
  ct.tri.vertices = band.x;
  ct.tri.t2v.resize(nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) ct.tri.t2v[t][i] = local.at(band.t2v[t][i]);
  ct.tri.t2t = band.t2t;
  ct.t2c = band.t2c;
  // The first flips start from the triangles on the pair's seam edges.
  std::vector<std::uint32_t> seeds;
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) {
      if (ct.tri.t2t[t][i] == kNone) continue;
      const std::uint64_t key = edge_key(band.t2v[t][(i + 1) % 3], band.t2v[t][(i + 2) % 3]);
      if (std::binary_search(pair.edges.begin(), pair.edges.end(), key)) {
        seeds.push_back(t);
        break;
      }
    }
  PairReport rep;
  FlipOptions quiet = options.flips;
  quiet.count_edges = false;
  if (!seeds.empty()) {
    const FlipReport f1 = metric_flips(ct, band.metrics, quiet, seeds);
    rep.flips += f1.flips;
    rep.converged = f1.converged;
  }
  if (options.smooth.passes > 0) {
    std::vector<Vec2> x = ct.tri.vertices;
    SmoothOptions once = options.smooth;
    const SmoothReport sr = smooth_vertices(x, band.metrics, ct.tri.t2v, band.movable, spacing, once);
    rep.moves = sr.moves;
    // After the first flips the band is rho-Delaunay; the smoothing can only have spoilt the edges
    // of triangles with a moved vertex, so those are the seeds (an empty start would mean all).
    std::vector<std::uint32_t> touched;
    for (std::uint32_t t = 0; t < nt; ++t) {
      const auto& tv = ct.tri.t2v[t];
      if (x[tv[0]] != ct.tri.vertices[tv[0]] || x[tv[1]] != ct.tri.vertices[tv[1]] || x[tv[2]] != ct.tri.vertices[tv[2]])
        touched.push_back(t);
    }
    ct.tri.vertices = std::move(x);
    if (!touched.empty()) {
      const FlipReport f2 = metric_flips(ct, band.metrics, quiet, touched);
      rep.flips += f2.flips;
      rep.converged = rep.converged && f2.converged;
    }
  }
  band.x = std::move(ct.tri.vertices);
  for (std::size_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) band.t2v[t][i] = band.vertices[ct.tri.t2v[t][i]];
  band.t2t = std::move(ct.tri.t2t);
  band.t2c = std::move(ct.t2c);
  return rep;
}

}  // namespace bitemesh::parallel
