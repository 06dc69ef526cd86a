// SPDX-License-Identifier: BSD-3-Clause
// The steps of the ControlSpacing constructor (control_spacing_steps.hpp).
#include "fields/control_spacing_steps.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "bitemesh/core/fields/background_field.hpp"

namespace bitemesh::detail {

Quadtree Quadtree::around(const Vec2& lo, const Vec2& hi) {
  Quadtree qt;
  qt.lo = lo;
  qt.hi = hi;
  qt.size = std::max(hi.x() - lo.x(), hi.y() - lo.y()) * (1 + 1e-9);
  qt.origin = lo - Vec2::Constant(qt.size * 1e-10);
  return qt;
}

// --- Demand -----------------------------------------------------------------------------------

Demand::Demand(const Domain& domain, const MetricField* numerical, const SpacingOptions& options, const Executor* executor,
               const MetricField* reported)
    : numerical_(numerical), reported_(reported ? reported : numerical), o_(options), executor_(executor) {
  if (options.lfs_divisor > 0) {
    // With a numerical metric, a corner is judged in it (lfs.hpp): the trailing edge of an airfoil
    // under a boundary layer along it is 16 degrees in the plane and 134 in the metric, and its
    // two sides, kept apart as a sharp corner's, shrank the spacing along them to the distance
    // between them (the naca conformity case: min Q 0.242 against the input, 0.505 without).
    LocalFeatureSize::CornerMetric corner;
    if (numerical) corner = [numerical](const Vec2& x) { return numerical->at(x); };
    lfs_ = std::make_unique<LocalFeatureSize>(domain, LocalFeatureSize::kDefaultCurveTurn, corner);
  }
  for (const Domain::SizePoint& sp : domain.size_points) {
    size_points_.push_back(sp.at);
    sizes_.push_back(sp.size);
  }
  std::vector<index::Box> boxes;
  for (const Vec2& x : size_points_) boxes.push_back(index::Box::around(x.x(), x.y()));
  size_tree_ = index::BoxTree(boxes);
}

// Sizes asked for at vertices (Domain::size_points: chords that the Hausdorff tolerance
// shortened), extended 1-Lipschitz like the lfs: size(p) = min over v of s_v + |p - v|. The nearest
// vertices are examined in doubling batches until the next one is further than the answer (s_v >=
// 0, so no further vertex can do better).
double Demand::size_at(const Vec2& p) const {
  std::vector<std::uint32_t> ids;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 8;; k *= 2) {
    k = std::min(k, size_points_.size());
    ids.clear();
    size_tree_.query_nearest(p.x(), p.y(), static_cast<unsigned>(k), ids);
    double far = 0.0;
    for (const std::uint32_t i : ids) {
      const double d = (size_points_[i] - p).norm();
      best = std::min(best, sizes_[i] + d);
      far = std::max(far, d);
    }
    if (k == size_points_.size() || far >= best) return best;
  }
}

// `num` is the numerical metric at p, if there is one.
Metric Demand::geometric(const Vec2& p, const Metric* num) const {
  Metric m;
  if (lfs_) {
    // A size above hmax or above the numerical metric's largest radius changes nothing (the
    // intersection keeps the smaller radius in every direction, the clamp takes hmax), so the lfs
    // search may stop there. Near a curve that is one feature over a long way (a circle, an airfoil
    // whose trailing edge the metric opens) the exact lfs is found far away: on naca0012/wall
    // the cap saves 1.1 G of 6.2 G instructions.
    double cap = o_.hmax;
    if (num) cap = std::min(cap, 1.0 / std::sqrt(std::max(sym_eigen(*num).l_min, 0.0)));
    const Metric g = metric_isotropic(lfs_->at(p, cap * o_.lfs_divisor) / o_.lfs_divisor);
    m = num ? intersect(*num, g) : g;
  } else {
    m = *num;
  }
  if (!sizes_.empty()) m = intersect(m, metric_isotropic(size_at(p)));
  return m;
}

Metric Demand::with(const Vec2& p, const Metric* num) const { return ControlSpacing::clamp(geometric(p, num), o_); }

void Demand::stages_all(std::span<const Vec2> points, std::span<Metric> numerical, std::span<Metric> geometric_out,
                        std::span<Metric> limited) const {
  constexpr std::size_t kChunk = 64;
  const double no_limit = std::numeric_limits<double>::infinity();
  std::vector<std::exception_ptr> failed(chunk_count(points.size(), kChunk));
  for_chunks(executor_, points.size(), kChunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    try {
      reported_->at_many(points.subspan(b, e - b), numerical.subspan(b, e - b));
      for (std::size_t k = b; k < e; ++k) {
        geometric_out[k] = geometric(points[k], &numerical[k]);
        limited[k] = clamp_radii(geometric_out[k], o_.hmin, o_.hmax, no_limit);
      }
    } catch (...) {
      failed[c] = std::current_exception();
    }
  });
  for (const std::exception_ptr& f : failed)
    if (f) std::rethrow_exception(f);
}

Metric Demand::at(const Vec2& p) const {
  if (!numerical_) return with(p, nullptr);
  const Metric m = numerical_->at(p);
  return with(p, &m);
}

// An ExpressionField takes its evaluator once per chunk, not once per point, and two threads no
// longer queue on its lock (on the 1e6-triangle square the refinement took 0.08 s on 1 thread and
// 0.13 s on 2 before). A chunk whose batch throws is redone point by point, so that an earlier
// point's own error is not hidden by the batch's.
void Demand::at_all(std::span<const Vec2> points, std::span<Metric> out) const {
  constexpr std::size_t kChunk = 64;
  const std::size_t n = points.size();
  std::vector<std::exception_ptr> failed(chunk_count(n, kChunk));
  for_chunks(executor_, n, kChunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    const std::span<const Vec2> batch = points.subspan(b, e - b);
    try {
      if (numerical_) {
        bool batched = true;
        try {
          numerical_->at_many(batch, out.subspan(b, e - b));
        } catch (...) {
          batched = false;
        }
        for (std::size_t k = b; k < e; ++k) out[k] = batched ? with(points[k], &out[k]) : at(points[k]);
      } else {
        for (std::size_t k = b; k < e; ++k) out[k] = with(points[k], nullptr);
      }
    } catch (...) {
      failed[c] = std::current_exception();
    }
  });
  for (const std::exception_ptr& f : failed)
    if (f) std::rethrow_exception(f);
}

// --- refine -----------------------------------------------------------------------------------
namespace {

// A cell's 3 x 3 samples (corners, edge midpoints, centre), row by row from the lower left.
std::array<std::uint64_t, 9> sample_keys(const Cell& c) {
  const std::int64_t step = std::int64_t{1} << (kMaxLevel - c.level);  // half a cell, in fine units
  std::array<std::uint64_t, 9> keys{};
  for (std::int64_t sj = 0; sj <= 2; ++sj)
    for (std::int64_t si = 0; si <= 2; ++si)
      keys[static_cast<std::size_t>(3 * sj + si)] = sample_key((2 * c.i + si) * step, (2 * c.j + sj) * step);
  return keys;
}

// The samples at these keys (not sampled yet, no duplicates), evaluated concurrently on the
// executor: the metric evaluations are most of the spacing's time (the wall preset scans every
// wall segment per point, the lfs searches its features).
void sample_all(const Quadtree& qt, const Demand& demand, const std::vector<std::uint64_t>& keys, Samples& sampled,
                const Executor* executor) {
  const double fine = fine_unit(qt);
  std::vector<Vec2> points(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const double ix = static_cast<double>(keys[k] >> 32), iy = static_cast<double>(keys[k] & 0xffffffffu);
    points[k] = Vec2(qt.origin + Vec2(ix * fine, iy * fine));
  }
  std::vector<Metric> evaluated(keys.size());
  demand.at_all(points, evaluated);
  // Their radii on the executor too (one eigen-decomposition each), the map's inserts in order.
  std::vector<std::array<double, 2>> radii(keys.size());
  for_chunks(executor, keys.size(), 1024, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const SymEigen se = sym_eigen(evaluated[k]);
      radii[k] = {1.0 / std::sqrt(se.l_max), 1.0 / std::sqrt(se.l_min)};
    }
  });
  sampled.reserve(sampled.size() + keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) sampled.try_emplace(keys[k], Sample{evaluated[k], radii[k][0], radii[k][1]});
}

// A cell of the refinement's current level, with the feature points inside it.
struct Entry {
  std::int32_t idx;
  std::vector<std::uint32_t> vertices;
};

// Whether the refinement splits the cell of `entry` (its samples all taken): see the header.
class SplitRule {
 public:
  SplitRule(const Quadtree& qt, const Samples& sampled, const std::vector<double>& feature_r_max, const SpacingOptions& o)
      : qt_(qt), sampled_(sampled), feature_r_max_(feature_r_max), o_(o) {
    ratio_hi_ = (1.0 + o.cell_tolerance) * (1.0 + o.cell_tolerance);
    ratio_lo_ = 1.0 / ratio_hi_;
  }
  bool refinable(const Cell& c) const { return c.level < kMaxLevel && qt_.touches_box(c); }
  bool operator()(const Entry& entry) const {
    const Cell c = qt_.cells[entry.idx];
    if (!refinable(c)) return false;
    const double s = qt_.cell_size(c.level);
    const std::array<std::uint64_t, 9> keys = sample_keys(c);
    std::array<const Sample*, 9> at{};
    double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0, r_max_min = r_min;
    for (std::size_t q = 0; q < 9; ++q) {
      const Sample& x = *sampled_.find(keys[q]);
      at[q] = &x;
      r_min = std::min(r_min, x.r_min);
      r_max = std::max(r_max, x.r_max);
      r_max_min = std::min(r_max_min, x.r_max);
    }
    double vertex_r = std::numeric_limits<double>::infinity();
    for (const std::uint32_t v : entry.vertices) vertex_r = std::min(vertex_r, feature_r_max_[v]);
    const bool for_vertex = s > o_.cell_factor * vertex_r;
    // A feature point that asks for less than every sample of its cell (a dip of the lfs at a
    // corner or a sharply bent curve) is invisible to the interpolation: split down to its size.
    const bool unresolved = s > vertex_r && vertex_r * (1.0 + o_.cell_tolerance) < r_max_min;
    if (s <= r_min && !for_vertex && !unresolved) return false;  // the floor
    if (for_vertex || unresolved || s > o_.cell_factor * r_max) return true;
    const Metric &m00 = at[0]->m, &m20 = at[2]->m, &m02 = at[6]->m, &m22 = at[8]->m;
    return !close(at[1]->m, 0.5 * (m00 + m20)) || !close(at[3]->m, 0.5 * (m00 + m02)) ||
           !close(at[5]->m, 0.5 * (m20 + m22)) || !close(at[7]->m, 0.5 * (m02 + m22)) ||
           !close(at[4]->m, 0.25 * (m00 + m20 + m02 + m22));
  }

 private:
  bool close(const Metric& m, const Metric& approx) const {  // radii within the tolerance in every direction
    const Metric w = metric_inv_sqrt(approx);
    const SymEigen e = sym_eigen(w * m * w);
    return e.l_min >= ratio_lo_ && e.l_max <= ratio_hi_;
  }

  const Quadtree& qt_;
  const Samples& sampled_;
  const std::vector<double>& feature_r_max_;
  const SpacingOptions& o_;
  double ratio_hi_ = 1, ratio_lo_ = 1;
};

}  // namespace

// Level by level (breadth first): the samples that a level's cells need are evaluated together,
// then the cells are decided in order. The cells, and so the background, are numbered in that
// order whatever the executor.
Quadtree refine(const Domain& domain, const Demand& demand, const SpacingOptions& o, Samples& sampled,
                const Executor* executor) {
  Vec2 lo = domain.vertices[0], hi = lo;
  for (const Vec2& v : domain.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  Quadtree qt = Quadtree::around(lo, hi);
  // Feature points too: the input's vertices and the numerical field's own (a background mesh's
  // vertices). A cell holding one is split until it is no larger than cell_factor times the
  // largest radius demanded there, so that a feature smaller than a coarse cell (an airfoil in a
  // far field, whose lfs the cell's nine samples would miss; a shock that a background mesh
  // resolves) is resolved. Those inside the domain's box only.
  std::vector<Vec2> features(domain.vertices.begin(), domain.vertices.end());
  features.insert(features.end(), demand.size_points().begin(), demand.size_points().end());
  if (demand.numerical())
    for (const Vec2& p : demand.numerical()->feature_points())
      if (p.x() >= lo.x() && p.y() >= lo.y() && p.x() <= hi.x() && p.y() <= hi.y()) features.push_back(p);
  std::vector<double> feature_r_max(features.size());
  for (std::size_t v = 0; v < features.size(); ++v) feature_r_max[v] = 1.0 / std::sqrt(sym_eigen(demand.at(features[v])).l_min);
  const SplitRule must_split(qt, sampled, feature_r_max, o);

  std::vector<Entry> level(1), next;
  level[0].idx = 0;
  for (std::uint32_t v = 0; v < features.size(); ++v) level[0].vertices.push_back(v);
  std::vector<std::uint64_t> wanted;
  std::vector<std::uint8_t> split_cell;
  while (!level.empty()) {
    wanted.clear();
    for (const Entry& entry : level)
      if (must_split.refinable(qt.cells[entry.idx]))
        for (const std::uint64_t key : sample_keys(qt.cells[entry.idx]))
          if (!sampled.contains(key)) wanted.push_back(key);
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
    sample_all(qt, demand, wanted, sampled, executor);
    // Whether each cell of the level is split: its samples are all in `sampled` now, so the
    // decisions (five eigen-decompositions per cell) run concurrently; the splits are then made
    // in order, so the cells are numbered as by one serial pass.
    split_cell.assign(level.size(), 0);
    for_chunks(executor, level.size(), 256, [&](std::size_t, std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) split_cell[k] = must_split(level[k]) ? 1 : 0;
    });
    next.clear();
    for (std::size_t li = 0; li < level.size(); ++li) {
      if (!split_cell[li]) continue;
      Entry& entry = level[li];
      const std::int32_t idx = entry.idx;
      const Cell c = qt.cells[idx];
      const double s = qt.cell_size(c.level);
      qt.split(idx);
      if (qt.leaves() > o.max_cells)
        throw BudgetExceeded("the background quadtree needs more than " + std::to_string(o.max_cells) +
                                 " cells to resolve the metric: the sizes asked for are too small for this domain "
                                 "(raise hmin or the cell limit)",
                             {domain.source, 0, ""});
      const Vec2 mid = qt.corner(c) + Vec2(0.5 * s, 0.5 * s);
      std::array<Entry, 4> children;
      for (int k = 0; k < 4; ++k) children[static_cast<std::size_t>(k)].idx = qt.cells[idx].child + k;
      for (const std::uint32_t v : entry.vertices) {
        const Vec2& x = features[v];
        children[static_cast<std::size_t>((x.x() >= mid.x() ? 1 : 0) + (x.y() >= mid.y() ? 2 : 0))].vertices.push_back(v);
      }
      for (Entry& child : children) next.push_back(std::move(child));
    }
    std::swap(level, next);
  }
  return qt;
}

// --- balance ----------------------------------------------------------------------------------

// The worklist starts from the leaves that violate it now, found on the executor: the others never
// will (splits only make their neighbours finer), so the splits are those of a worklist of every
// leaf, in the same order (the same cells, numbered alike).
void balance(Quadtree& qt, const SpacingOptions& o, const std::string& source, const Executor* executor) {
  std::vector<std::int32_t> queue;
  {
    const auto n = static_cast<std::int32_t>(qt.cells.size());
    std::vector<std::uint8_t> violates(qt.cells.size(), 0);
    for_chunks(executor, qt.cells.size(), 1024, [&](std::size_t, std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const Cell& c = qt.cells[k];
        if (c.child >= 0) continue;
        for (const Vec2& p : qt.probes(c))
          if (qt.contains(p) && qt.cells[qt.locate(p)].level < c.level - 1) violates[k] = 1;
      }
    });
    for (std::int32_t k = 0; k < n; ++k)
      if (violates[k]) queue.push_back(k);
  }
  while (!queue.empty()) {
    const std::int32_t idx = queue.back();
    queue.pop_back();
    const Cell c = qt.cells[idx];
    if (c.child >= 0) continue;
    for (const Vec2& p : qt.probes(c)) {
      if (!qt.contains(p)) continue;
      const std::int32_t n = qt.locate(p);
      if (qt.cells[n].level < c.level - 1) {
        qt.split(n);
        for (int k = 0; k < 4; ++k) queue.push_back(qt.cells[n].child + k);
        queue.push_back(idx);
      }
    }
    if (qt.leaves() > o.max_cells)
      throw BudgetExceeded("the balanced background quadtree needs more than " + std::to_string(o.max_cells) + " cells",
                           {source, 0, ""});
  }
}

// --- triangulate_leaves -----------------------------------------------------------------------

Background triangulate_leaves(const Quadtree& qt, const std::string& source, const Executor* executor) {
  Background bg;
  std::vector<std::int32_t> used;
  for (std::int32_t k = 0; k < static_cast<std::int32_t>(qt.cells.size()); ++k)
    if (qt.cells[k].child < 0 && qt.touches_box(qt.cells[k])) {
      used.push_back(k);
      bg.deepest = std::max(bg.deepest, qt.cells[k].level);
    }
  bg.cells = used.size();
  const int deepest = bg.deepest;
  const double unit = std::ldexp(qt.size, -(deepest + 1));
  Mesh& mesh = bg.mesh;
  mesh.source = "control spacing background of " + source;
  FlatMap<std::uint32_t> node_of;
  node_of.reserve(used.size() + used.size() / 2);
  auto node = [&](std::int64_t ix, std::int64_t iy) {
    const std::uint64_t key = (static_cast<std::uint64_t>(ix) << 32) | static_cast<std::uint64_t>(iy);
    const auto [it, fresh] = node_of.try_emplace(key, static_cast<std::uint32_t>(mesh.vertices.size()));
    if (fresh) {
      mesh.vertices.push_back(qt.origin + Vec2(static_cast<double>(ix) * unit, static_cast<double>(iy) * unit));
      mesh.vertex_refs.push_back(0);
      bg.node_key.push_back(key);
    }
    return *it;
  };
  // Which edges of each leaf have a finer neighbour across (a node at their midpoint), on the
  // executor; the nodes are then numbered in leaf order.
  std::vector<std::array<bool, 4>> finer(used.size());
  for_chunks(executor, used.size(), 1024, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t u = b; u < e; ++u) {
      const Cell& c = qt.cells[used[u]];
      const std::array<Vec2, 4> p = qt.probes(c);
      for (std::size_t q = 0; q < 4; ++q) finer[u][q] = qt.contains(p[q]) && qt.cells[qt.locate(p[q])].level > c.level;
    }
  });
  for (std::size_t u = 0; u < used.size(); ++u) {
    const Cell& c = qt.cells[used[u]];
    const std::int64_t n = std::int64_t{1} << (deepest + 1 - c.level), h = n / 2;
    const std::int64_t i0 = c.i * n, j0 = c.j * n;
    const std::array<bool, 4>& mid = finer[u];
    // Boundary nodes counter-clockwise from the lower-left corner.
    std::uint32_t ring[8];
    int m = 0;
    ring[m++] = node(i0, j0);
    if (mid[0]) ring[m++] = node(i0 + h, j0);
    ring[m++] = node(i0 + n, j0);
    if (mid[1]) ring[m++] = node(i0 + n, j0 + h);
    ring[m++] = node(i0 + n, j0 + n);
    if (mid[2]) ring[m++] = node(i0 + h, j0 + n);
    ring[m++] = node(i0, j0 + n);
    if (mid[3]) ring[m++] = node(i0, j0 + h);
    if (m == 4) {
      mesh.t2v.push_back({ring[0], ring[1], ring[2]});
      mesh.t2v.push_back({ring[0], ring[2], ring[3]});
    } else {
      const std::uint32_t centre = node(i0 + h, j0 + h);
      for (int q = 0; q < m; ++q) mesh.t2v.push_back({centre, ring[q], ring[(q + 1) % m]});
    }
  }
  mesh.triangle_refs.assign(mesh.t2v.size(), 0);
  return bg;
}

// --- node_metrics -----------------------------------------------------------------------------

// A node sits where the refinement sampled already (a leaf's corner, edge midpoint or centre),
// except around cells the 2:1 balance split: take the sample, computed at the same point
// (qt.origin + i * fine equals qt.origin + (i >> shift) * unit exactly, both scales being powers of
// two), and evaluate the others.
std::vector<Metric> node_metrics(const Background& bg, const Samples& sampled, const Demand& demand) {
  std::vector<Metric> metrics(bg.mesh.vertices.size());
  const int shift = kMaxLevel - bg.deepest;
  std::vector<std::uint32_t> missing;
  for (std::uint32_t v = 0; v < bg.node_key.size(); ++v) {
    const std::uint64_t ix = bg.node_key[v] >> 32, iy = bg.node_key[v] & 0xffffffffu;
    if (const Sample* at = sampled.find(((ix << shift) << 32) | (iy << shift))) {
      metrics[v] = at->m;
    } else {
      missing.push_back(v);
    }
  }
  std::vector<Vec2> points(missing.size());
  for (std::size_t k = 0; k < missing.size(); ++k) points[k] = bg.mesh.vertices[missing[k]];
  std::vector<Metric> at_missing(missing.size());
  demand.at_all(points, at_missing);
  for (std::size_t k = 0; k < missing.size(); ++k) metrics[missing[k]] = at_missing[k];
  return metrics;
}

// --- smooth_lipschitz (Def 4.19) ----------------------------------------------------------------
namespace {

// The neighbours of each node (flat: nbr[first[v] .. first[v + 1])), sorted, each once.
struct Neighbours {
  std::vector<std::uint32_t> first, nbr;
  std::span<const std::uint32_t> of(std::uint32_t v) const {
    return std::span<const std::uint32_t>(nbr.data() + first[v], first[v + 1] - first[v]);
  }
};

Neighbours neighbours_of(const Mesh& mesh, std::size_t nn) {
  Neighbours out;
  out.first.assign(nn + 1, 0);
  std::vector<std::uint32_t> fill(nn + 1, 0);
  for (const auto& t : mesh.t2v)
    for (const std::uint32_t v : t) fill[v + 1] += 2;
  for (std::size_t v = 0; v < nn; ++v) fill[v + 1] += fill[v];
  std::vector<std::uint32_t> all(fill[nn]);
  for (const auto& t : mesh.t2v)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      all[fill[a]++] = b;
      all[fill[b]++] = a;
    }
  std::uint32_t begin = 0;
  for (std::size_t v = 0; v < nn; ++v) {
    const std::uint32_t end = fill[v];  // each slot range now ends where the next begins
    std::sort(all.begin() + begin, all.begin() + end);
    const auto last = std::unique(all.begin() + begin, all.begin() + end);
    out.nbr.insert(out.nbr.end(), all.begin() + begin, last);
    out.first[v + 1] = static_cast<std::uint32_t>(out.nbr.size());
    begin = end;
  }
  return out;
}

// e <= m (e's ellipse holds m's: m - e positive semi-definite) leaves intersect(m, e) = m; the test
// is a few flops, against an eigen-decomposition for the intersection.
bool holds(const Metric& e, const Metric& m) {
  const Metric d = m - e;
  const double tol = 1e-12 * (std::abs(m(0, 0)) + std::abs(m(1, 1)));
  return d(0, 0) >= -tol && d(1, 1) >= -tol && d(0, 0) * d(1, 1) - d(0, 1) * d(0, 1) >= -tol * tol;
}

// A node's radii and axis, kept with its metric, so that Def 4.5's expansion of a neighbour costs
// a few flops instead of an eigen-decomposition per edge.
struct Axes {
  double r_major, r_minor;
  Vec2 v;  // the axis of r_minor (the eigenvector of the larger eigenvalue)
};

Axes axes_of(const Metric& m) {
  const SymEigen e = sym_eigen(m);
  return Axes{1.0 / std::sqrt(e.l_min), 1.0 / std::sqrt(e.l_max), e.v_max};
}

Metric expanded(const Axes& a, double c) {  // expand(m, c) of the metric whose axes are a
  const double along = 1.0 / ((a.r_minor + c) * (a.r_minor + c)), across = 1.0 / ((a.r_major + c) * (a.r_major + c));
  Metric e;
  e(0, 0) = along * a.v.x() * a.v.x() + across * a.v.y() * a.v.y();
  e(1, 1) = along * a.v.y() * a.v.y() + across * a.v.x() * a.v.x();
  e(0, 1) = e(1, 0) = (along - across) * a.v.x() * a.v.y();
  return e;
}

}  // namespace

// Gauss-Seidel on a worklist: every node once in index order, then the neighbours of each node
// that changed, first in first out, until nothing changes. The work follows the changes rather
// than sweeping every node per pass (annulus/wall: 36 sweeps of 24k nodes before). The bound:
// max_passes relaxations per node on average. (Tried and dropped in session 7: a colored
// worklist, whose colors relax concurrently; on lshape/rotated it took 21 passes against 15 and
// gave 96.69 % of edges in range against 97.87 %: docs/parallel.md.)
LipschitzSmoothing smooth_lipschitz(const Mesh& mesh, std::vector<Metric>& metrics, double alpha, int max_passes,
                                    SpacingOptions::GradationSpace space) {
  LipschitzSmoothing out;
  const std::size_t nn = metrics.size();
  const Neighbours nb = neighbours_of(mesh, nn);
  std::vector<std::uint8_t> reduced(nn, 0);
  std::vector<Axes> axes(nn);
  const bool in_metric = space == SpacingOptions::GradationSpace::kMetric;
  const bool mixed = space == SpacingOptions::GradationSpace::kMixed;
  if (!in_metric)
    for (std::size_t v = 0; v < nn; ++v) axes[v] = axes_of(metrics[v]);
  auto relax = [&](std::uint32_t v) {
    Metric m = metrics[v];
    for (const std::uint32_t u : nb.of(v)) {
      const Vec2 d = mesh.vertices[v] - mesh.vertices[u];
      Metric e;
      if (in_metric) {
        const double f = 1.0 + alpha * std::sqrt(d.dot(metrics[u] * d));  // every radius times f
        e = metrics[u] / (f * f);
      } else if (mixed) {  // each radius the larger of r + alpha d and r (1 + alpha d_M)
        const Axes& a = axes[u];
        const double f = 1.0 + alpha * std::sqrt(d.dot(metrics[u] * d)), c = alpha * d.norm();
        e = expanded(Axes{std::max(a.r_major + c, a.r_major * f), std::max(a.r_minor + c, a.r_minor * f), a.v}, 0.0);
      } else {
        e = expanded(axes[u], alpha * d.norm());
      }
      if (!holds(e, m)) m = intersect(m, e);
    }
    // Changes at the rounding level of the intersection are not changes: it keeps passes finite.
    if ((m - metrics[v]).norm() > 1e-10 * metrics[v].norm()) {
      metrics[v] = m;
      if (!in_metric) axes[v] = axes_of(m);
      reduced[v] = 1;
      return true;
    }
    return false;
  };
  std::vector<std::uint32_t> work(nn);
  for (std::size_t v = 0; v < nn; ++v) work[v] = static_cast<std::uint32_t>(v);
  std::vector<std::uint8_t> queued(nn, 1);
  std::size_t head = 0, relaxations = 0;
  const std::size_t cap = static_cast<std::size_t>(std::max(max_passes, 1)) * nn;
  while (head < work.size() && relaxations < cap) {
    const std::uint32_t v = work[head++];
    queued[v] = 0;
    ++relaxations;
    if (relax(v))
      for (const std::uint32_t u : nb.of(v))
        if (!queued[u]) {
          queued[u] = 1;
          work.push_back(u);
        }
    if (head > 4096 && 2 * head > work.size()) {  // drop the consumed front
      work.erase(work.begin(), work.begin() + static_cast<std::ptrdiff_t>(head));
      head = 0;
    }
  }
  out.passes = static_cast<int>((relaxations + nn - 1) / std::max<std::size_t>(nn, 1));
  out.converged = head >= work.size();
  out.reduced = static_cast<std::size_t>(std::count(reduced.begin(), reduced.end(), 1));
  return out;
}

// --- fidelity ---------------------------------------------------------------------------------

Fidelity fidelity(const BackgroundMeshField& field, std::span<const Metric> node_metrics, const Demand& demand,
                  std::span<const Vec2> points, double tolerance, const Executor* executor) {
  std::vector<Metric> want(points.size());
  demand.at_all(points, want);
  std::vector<double> error(points.size(), 0.0);
  for_chunks(executor, points.size(), 1024, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const BackgroundMeshField::Location loc = field.locate(points[k]);
      const auto& t = field.mesh().t2v[loc.triangle];
      const std::array<Metric, 3> m{node_metrics[t[0]], node_metrics[t[1]], node_metrics[t[2]]};
      const Metric have = interpolate(m, loc.weights);
      // radii of `have` over those of `want`, direction by direction: 1 / sqrt of the eigenvalues of
      // W have W with W = want^-1/2
      const Metric w = metric_inv_sqrt(want[k]);
      const SymEigen s = sym_eigen(w * have * w);
      error[k] = std::max(std::abs(1.0 / std::sqrt(s.l_min) - 1.0), std::abs(1.0 / std::sqrt(s.l_max) - 1.0));
    }
  });
  Fidelity f;
  f.samples = points.size();
  for (std::size_t k = 0; k < points.size(); ++k) {
    f.within += error[k] <= tolerance;
    if (error[k] > f.worst) f.worst = error[k], f.worst_at = points[k];
  }
  return f;
}

std::vector<Vec2> fidelity_points(const Domain& domain, const MetricField* numerical, std::size_t max_feature,
                                  std::size_t random) {
  const DomainInterior interior(domain);
  std::vector<Vec2> out;
  if (numerical) {
    const std::span<const Vec2> f = numerical->feature_points();
    const std::size_t stride = std::max<std::size_t>(1, (f.size() + max_feature - 1) / std::max<std::size_t>(max_feature, 1));
    for (std::size_t k = 0; k < f.size(); k += stride)
      if (interior.classify(f[k]) == 1) out.push_back(f[k]);
  }
  Vec2 lo = domain.vertices[0], hi = lo;
  for (const Vec2& v : domain.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  std::uint64_t state = 0x9e3779b97f4a7c15ull;  // splitmix64: the same points on every machine
  auto uniform = [&] {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (std::size_t tries = 0, found = 0; found < random && tries < 20 * random; ++tries) {
    const Vec2 p(lo.x() + uniform() * (hi.x() - lo.x()), lo.y() + uniform() * (hi.y() - lo.y()));
    if (interior.classify(p) == 1) out.push_back(p), ++found;
  }
  return out;
}

// --- metric_area ------------------------------------------------------------------------------

// Chunks summed in order: the same bits with any executor.
double metric_area(const Mesh& mesh, std::span<const Metric> metrics, const Domain& domain, const Executor* executor) {
  const DomainInterior interior(domain);
  const std::array<double, 3> third{1.0 / 3, 1.0 / 3, 1.0 / 3};
  constexpr std::size_t kAreaChunk = 4096;
  std::vector<double> partial(chunk_count(mesh.t2v.size(), kAreaChunk), 0.0);
  for_chunks(executor, mesh.t2v.size(), kAreaChunk, [&](std::size_t chunk, std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const auto& t = mesh.t2v[k];
      const Vec2 &pa = mesh.vertices[t[0]], &pb = mesh.vertices[t[1]], &pc = mesh.vertices[t[2]];
      if (interior.classify((pa + pb + pc) / 3.0) != 1) continue;
      const std::array<Metric, 3> m{metrics[t[0]], metrics[t[1]], metrics[t[2]]};
      const double euclid = 0.5 * std::abs((pb - pa).x() * (pc - pa).y() - (pb - pa).y() * (pc - pa).x());
      partial[chunk] += euclid * std::sqrt(metric_det(interpolate(m, third)));
    }
  });
  double area = 0.0;
  for (const double a : partial) area += a;
  return area;
}

}  // namespace bitemesh::detail
