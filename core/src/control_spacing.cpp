#include "bitemesh/core/control_spacing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <exception>
#include <span>
#include <vector>

#include "bitemesh/core/lfs.hpp"
#include "bitemesh/index/box_tree.hpp"
#include "flat_map.hpp"

namespace bitemesh {
namespace {

// Quadtree cells stay above 2^-28 of the root: node keys then fit 32 bits per axis.
constexpr int kMaxLevel = 28;

struct Cell {
  std::int64_t i = 0, j = 0;  // position in cells of this level
  int level = 0;
  std::int32_t child = -1;    // first of four children, or -1 for a leaf
};

struct Quadtree {
  Vec2 origin{0, 0};
  double size = 1.0;
  std::vector<Cell> cells{Cell{}};

  // size * 2^-level, exactly ldexp(size, -level) (a power of two scales without rounding), by a
  // table: glibc's ldexp was 8 % of the wall case's spacing, through locate() and the probes.
  double cell_size(int level) const { return size * kHalves[static_cast<std::size_t>(level)]; }
  static constexpr std::array<double, 64> kHalves = [] {
    std::array<double, 64> h{};
    double x = 1.0;
    for (double& v : h) v = x, x *= 0.5;
    return h;
  }();
  Vec2 corner(const Cell& c) const {
    const double s = cell_size(c.level);
    return origin + Vec2(static_cast<double>(c.i) * s, static_cast<double>(c.j) * s);
  }
  bool contains(const Vec2& p) const {
    return p.x() >= origin.x() && p.y() >= origin.y() && p.x() < origin.x() + size && p.y() < origin.y() + size;
  }
  // The leaf containing p (p inside the root).
  std::int32_t locate(const Vec2& p) const {
    std::int32_t idx = 0;
    while (cells[idx].child >= 0) {
      const Cell& c = cells[idx];
      const double half = cell_size(c.level + 1);
      const Vec2 mid = corner(c) + Vec2(half, half);
      idx = c.child + (p.x() >= mid.x() ? 1 : 0) + (p.y() >= mid.y() ? 2 : 0);
    }
    return idx;
  }
  void split(std::int32_t idx) {
    const Cell c = cells[idx];  // copy: push_back may reallocate
    cells[idx].child = static_cast<std::int32_t>(cells.size());
    for (int k = 0; k < 4; ++k) cells.push_back(Cell{2 * c.i + (k & 1), 2 * c.j + (k >> 1), c.level + 1, -1});
  }
};

void check_options(const SpacingOptions& o) {
  auto bad = [](const std::string& what) { throw InvalidInput(what, {{}, 0, "spacing options"}); };
  if (!(std::isfinite(o.hmin) && o.hmin >= 0)) bad("hmin must be finite and >= 0");
  if (!(o.hmax > 0) || std::isnan(o.hmax)) bad("hmax must be positive");
  if (o.hmin > o.hmax) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "hmin (%.9g) exceeds hmax (%.9g)", o.hmin, o.hmax);
    bad(buf);
  }
  if (!(o.max_anisotropy >= 1) || !std::isfinite(o.max_anisotropy)) bad("the maximum anisotropy must be finite and >= 1");
  if (!std::isfinite(o.alpha)) bad("alpha must be finite");
  if (!(o.cell_factor > 0) || !std::isfinite(o.cell_factor)) bad("the background cell factor must be positive");
  if (!(o.cell_tolerance > 0) || !std::isfinite(o.cell_tolerance)) bad("the background cell tolerance must be positive");
  if (!(o.max_vertices > 0)) bad("the vertex budget must be positive");
  if (!std::isfinite(o.lfs_divisor)) bad("the lfs divisor must be finite");
}

}  // namespace

Metric ControlSpacing::clamp(const Metric& m, const SpacingOptions& o) {
  return clamp_radii(m, o.hmin, o.hmax, o.max_anisotropy);
}

ControlSpacing::ControlSpacing(const Domain& domain, const MetricField* numerical, const SpacingOptions& o,
                               const Executor* executor) {
  check_options(o);
  numerical_name_ = numerical ? numerical->describe() : "geometry only";
  const bool use_lfs = o.lfs_divisor > 0;
  if (!numerical && !use_lfs) throw InvalidInput("no numerical metric and no geometry metric", {{}, 0, "spacing options"});
  std::unique_ptr<LocalFeatureSize> lfs;
  if (use_lfs) lfs = std::make_unique<LocalFeatureSize>(domain);

  // Sizes asked for at vertices (Domain::vertex_sizes: chords that the Hausdorff tolerance
  // shortened), extended 1-Lipschitz like the lfs: size(p) = min over v of s_v + |p - v|. The
  // nearest vertices are examined in doubling batches until the next one is further than the
  // answer (s_v >= 0, so no further vertex can do better).
  std::vector<Vec2> size_points;
  std::vector<double> sizes;
  for (const Domain::SizePoint& sp : domain.size_points) {
    size_points.push_back(sp.at);
    sizes.push_back(sp.size);
  }
  index::BoxTree size_tree;
  {
    std::vector<index::Box> boxes;
    for (const Vec2& x : size_points) boxes.push_back(index::Box::around(x.x(), x.y()));
    size_tree = index::BoxTree(boxes);
  }
  auto size_at = [&](const Vec2& p) {
    std::vector<std::uint32_t> ids;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 8;; k *= 2) {
      k = std::min(k, size_points.size());
      ids.clear();
      size_tree.query_nearest(p.x(), p.y(), static_cast<unsigned>(k), ids);
      double far = 0.0;
      for (const std::uint32_t i : ids) {
        const double d = (size_points[i] - p).norm();
        best = std::min(best, sizes[i] + d);
        far = std::max(far, d);
      }
      if (k == size_points.size() || far >= best) return best;
    }
  };

  // The metric demanded at p: numerical n geometry (the lfs, and the sizes above), clamped; `num`
  // is the numerical metric at p, if there is one.
  auto demand_with = [&](const Vec2& p, const Metric* num) {
    Metric m;
    if (use_lfs) {
      const Metric g = metric_isotropic(lfs->at(p) / o.lfs_divisor);
      m = num ? intersect(*num, g) : g;
    } else {
      m = *num;
    }
    if (!sizes.empty()) m = intersect(m, metric_isotropic(size_at(p)));
    return clamp(m, o);
  };
  auto demand = [&](const Vec2& p) {
    if (!numerical) return demand_with(p, nullptr);
    const Metric m = numerical->at(p);
    return demand_with(p, &m);
  };
  // out[k] = demand(at(k)) for k in [0, n), concurrently on the executor, the numerical field
  // evaluated a chunk at a time (at_many): an ExpressionField then takes its evaluator once per
  // chunk, not once per point, and two threads no longer queue on its lock (on the 1e6-triangle
  // square the refinement took 0.08 s on 1 thread and 0.13 s on 2 before). The first error in
  // index order reaches the caller whatever the executor: a chunk whose batch throws is redone
  // point by point, so that an earlier point's own error is not hidden by the batch's.
  constexpr std::size_t kDemandChunk = 64;
  auto demand_all = [&](std::size_t n, auto&& at, std::span<Metric> out) {
    std::vector<std::exception_ptr> failed(chunk_count(n, kDemandChunk));
    for_chunks(executor, n, kDemandChunk, [&](std::size_t c, std::size_t b, std::size_t e) {
      std::array<Vec2, kDemandChunk> points;
      for (std::size_t k = b; k < e; ++k) points[k - b] = at(k);
      const std::span<const Vec2> batch(points.data(), e - b);
      try {
        if (numerical) {
          bool batched = true;
          try {
            numerical->at_many(batch, out.subspan(b, e - b));
          } catch (...) {
            batched = false;
          }
          for (std::size_t k = b; k < e; ++k) out[k] = batched ? demand_with(points[k - b], &out[k]) : demand(points[k - b]);
        } else {
          for (std::size_t k = b; k < e; ++k) out[k] = demand_with(points[k - b], nullptr);
        }
      } catch (...) {
        failed[c] = std::current_exception();
      }
    });
    for (const std::exception_ptr& f : failed)
      if (f) std::rethrow_exception(f);
  };

  // Root: the bounding box of the domain, made square.
  Vec2 lo = domain.vertices[0], hi = lo;
  for (const Vec2& v : domain.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  Quadtree qt;
  qt.size = std::max(hi.x() - lo.x(), hi.y() - lo.y()) * (1 + 1e-9);
  qt.origin = lo - Vec2::Constant(qt.size * 1e-10);
  auto touches_box = [&](const Cell& c) {
    const Vec2 a = qt.corner(c);
    const double s = qt.cell_size(c.level);
    return a.x() <= hi.x() && a.y() <= hi.y() && a.x() + s >= lo.x() && a.y() + s >= lo.y();
  };

  // Refinement (see the header): a cell is split while it is larger than cell_factor times the
  // largest radius demanded at its 3 x 3 sample points, or while the metric at its edge midpoints
  // and centre differs from the average of the corner metrics by more than cell_tolerance in some
  // radius, unless it is already no larger than the smallest radius demanded (a floor, so that a
  // discontinuity does not refine for ever). A child's corners are its parent's samples, so the
  // values are kept by integer position (at the finest level's half-cell resolution) and computed
  // once.
  const double fine = std::ldexp(qt.size, -(kMaxLevel + 1));
  struct Sample {
    Metric m;
    double r_min, r_max;
  };
  detail::FlatMap<Sample> sampled;
  auto sample_key = [](std::int64_t ix, std::int64_t iy) {
    return (static_cast<std::uint64_t>(ix) << 32) | static_cast<std::uint64_t>(iy);
  };
  // The samples at these keys (not sampled yet, no duplicates), evaluated concurrently on the
  // executor: the metric evaluations are most of the spacing's time (the wall preset scans every
  // wall segment per point, the lfs searches its features).
  std::vector<Metric> evaluated;
  std::vector<std::array<double, 2>> radii;
  auto sample_all = [&](const std::vector<std::uint64_t>& keys) {
    evaluated.resize(keys.size());
    demand_all(
        keys.size(),
        [&](std::size_t k) {
          const double ix = static_cast<double>(keys[k] >> 32), iy = static_cast<double>(keys[k] & 0xffffffffu);
          return Vec2(qt.origin + Vec2(ix * fine, iy * fine));
        },
        evaluated);
    // Their radii on the executor too (one eigen-decomposition each), the map's inserts in order.
    radii.resize(keys.size());
    for_chunks(executor, keys.size(), 1024, [&](std::size_t, std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const SymEigen se = sym_eigen(evaluated[k]);
        radii[k] = {1.0 / std::sqrt(se.l_max), 1.0 / std::sqrt(se.l_min)};
      }
    });
    sampled.reserve(sampled.size() + keys.size());
    for (std::size_t k = 0; k < keys.size(); ++k) sampled.try_emplace(keys[k], Sample{evaluated[k], radii[k][0], radii[k][1]});
  };
  const double ratio_hi = (1.0 + o.cell_tolerance) * (1.0 + o.cell_tolerance), ratio_lo = 1.0 / ratio_hi;
  auto close = [&](const Metric& m, const Metric& approx) {  // radii within the tolerance in every direction
    const Metric w = metric_inv_sqrt(approx);
    const SymEigen e = sym_eigen(w * m * w);
    return e.l_min >= ratio_lo && e.l_max <= ratio_hi;
  };
  // Feature points too: the input's vertices and the numerical field's own (a background mesh's
  // vertices). A cell holding one is split until it is no larger than cell_factor times the
  // largest radius demanded there, so that a feature smaller than a coarse cell (an airfoil in a
  // far field, whose lfs the cell's nine samples would miss; a shock that a background mesh
  // resolves) is resolved. Those inside the domain's box only.
  std::vector<Vec2> features(domain.vertices.begin(), domain.vertices.end());
  features.insert(features.end(), size_points.begin(), size_points.end());
  if (numerical)
    for (const Vec2& p : numerical->feature_points())
      if (p.x() >= lo.x() && p.y() >= lo.y() && p.x() <= hi.x() && p.y() <= hi.y()) features.push_back(p);
  std::vector<double> vertex_r_max(features.size());
  for (std::size_t v = 0; v < features.size(); ++v) vertex_r_max[v] = 1.0 / std::sqrt(sym_eigen(demand(features[v])).l_min);
  struct Entry {
    std::int32_t idx;
    std::vector<std::uint32_t> vertices;  // feature points inside the cell
  };
  std::size_t leaves = 1;
  // Level by level (breadth first): the samples that a level's cells need are evaluated together,
  // then the cells are decided in order. The cells, and so the background, are numbered in that
  // order whatever the executor.
  auto refinable = [&](const Cell& c) { return c.level < kMaxLevel && touches_box(c); };
  // A cell's 3 x 3 samples (corners, edge midpoints, centre), row by row from the lower left.
  auto sample_keys = [&](const Cell& c) {
    const std::int64_t step = std::int64_t{1} << (kMaxLevel - c.level);  // half a cell, in fine units
    std::array<std::uint64_t, 9> keys{};
    for (std::int64_t sj = 0; sj <= 2; ++sj)
      for (std::int64_t si = 0; si <= 2; ++si)
        keys[static_cast<std::size_t>(3 * sj + si)] = sample_key((2 * c.i + si) * step, (2 * c.j + sj) * step);
    return keys;
  };
  std::vector<Entry> level(1), next;
  level[0].idx = 0;
  for (std::uint32_t v = 0; v < features.size(); ++v) level[0].vertices.push_back(v);
  std::vector<std::uint64_t> wanted;
  std::vector<std::uint8_t> split_cell;
  while (!level.empty()) {
    wanted.clear();
    for (const Entry& entry : level)
      if (refinable(qt.cells[entry.idx]))
        for (const std::uint64_t key : sample_keys(qt.cells[entry.idx]))
          if (!sampled.contains(key)) wanted.push_back(key);
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
    sample_all(wanted);
    // Whether each cell of the level is split: its samples are all in `sampled` now, so the
    // decisions (five eigen-decompositions per cell) run concurrently; the splits are then made
    // in order, so the cells are numbered as by one serial pass.
    auto must_split = [&](const Entry& entry) {
      const Cell c = qt.cells[entry.idx];
      if (!refinable(c)) return false;
      const double s = qt.cell_size(c.level);
      const std::array<std::uint64_t, 9> keys = sample_keys(c);
      std::array<const Sample*, 9> at{};
      double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0, r_max_min = r_min;
      for (std::size_t q = 0; q < 9; ++q) {
        const Sample& x = *sampled.find(keys[q]);
        at[q] = &x;
        r_min = std::min(r_min, x.r_min);
        r_max = std::max(r_max, x.r_max);
        r_max_min = std::min(r_max_min, x.r_max);
      }
      double vertex_r = std::numeric_limits<double>::infinity();
      for (const std::uint32_t v : entry.vertices) vertex_r = std::min(vertex_r, vertex_r_max[v]);
      const bool for_vertex = s > o.cell_factor * vertex_r;
      // A feature point that asks for less than every sample of its cell (a dip of the lfs at a
      // corner or a sharply bent curve) is invisible to the interpolation: split down to its size.
      const bool unresolved = s > vertex_r && vertex_r * (1.0 + o.cell_tolerance) < r_max_min;
      if (s <= r_min && !for_vertex && !unresolved) return false;  // the floor
      if (for_vertex || unresolved || s > o.cell_factor * r_max) return true;
      const Metric &m00 = at[0]->m, &m20 = at[2]->m, &m02 = at[6]->m, &m22 = at[8]->m;
      return !close(at[1]->m, 0.5 * (m00 + m20)) || !close(at[3]->m, 0.5 * (m00 + m02)) ||
             !close(at[5]->m, 0.5 * (m20 + m22)) || !close(at[7]->m, 0.5 * (m02 + m22)) ||
             !close(at[4]->m, 0.25 * (m00 + m20 + m02 + m22));
    };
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
      leaves += 3;
      if (leaves > o.max_cells)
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

  // 2:1 balance: a leaf's edge-neighbours are at most one level coarser. The probes of a cell:
  // points just across its four edges.
  auto probes_of = [&](const Cell& c) {
    const double s = qt.cell_size(c.level);
    const Vec2 a = qt.corner(c);
    return std::array<Vec2, 4>{a + Vec2(0.25 * s, -0.25 * s), a + Vec2(1.25 * s, 0.25 * s), a + Vec2(0.25 * s, 1.25 * s),
                               a + Vec2(-0.25 * s, 0.25 * s)};
  };
  // The worklist starts from the leaves that violate it now, found on the executor: the others
  // never will (splits only make their neighbours finer), so the splits are those of a worklist of
  // every leaf, in the same order (the same cells, numbered alike).
  std::vector<std::int32_t> queue;
  {
    const auto n = static_cast<std::int32_t>(qt.cells.size());
    std::vector<std::uint8_t> violates(qt.cells.size(), 0);
    for_chunks(executor, qt.cells.size(), 1024, [&](std::size_t, std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const Cell& c = qt.cells[k];
        if (c.child >= 0) continue;
        for (const Vec2& p : probes_of(c))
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
    for (const Vec2& p : probes_of(c)) {
      if (!qt.contains(p)) continue;
      const std::int32_t n = qt.locate(p);
      if (qt.cells[n].level < c.level - 1) {
        qt.split(n);
        leaves += 3;
        for (int k = 0; k < 4; ++k) queue.push_back(qt.cells[n].child + k);
        queue.push_back(idx);
      }
    }
    if (leaves > o.max_cells)
      throw BudgetExceeded("the balanced background quadtree needs more than " + std::to_string(o.max_cells) + " cells",
                         {domain.source, 0, ""});
  }

  // Conforming triangulation of the leaves that touch the domain's box.
  int deepest = 0;
  std::vector<std::int32_t> used;
  for (std::int32_t k = 0; k < static_cast<std::int32_t>(qt.cells.size()); ++k)
    if (qt.cells[k].child < 0 && touches_box(qt.cells[k])) {
      used.push_back(k);
      deepest = std::max(deepest, qt.cells[k].level);
    }
  const double unit = std::ldexp(qt.size, -(deepest + 1));
  Mesh mesh;
  mesh.source = "control spacing background of " + domain.source;
  detail::FlatMap<std::uint32_t> node_of;
  std::vector<std::uint64_t> node_key;  // of each node, in node order
  node_of.reserve(used.size() + used.size() / 2);
  auto node = [&](std::int64_t ix, std::int64_t iy) {
    const std::uint64_t key = (static_cast<std::uint64_t>(ix) << 32) | static_cast<std::uint64_t>(iy);
    const auto [it, fresh] = node_of.try_emplace(key, static_cast<std::uint32_t>(mesh.vertices.size()));
    if (fresh) {
      mesh.vertices.push_back(qt.origin + Vec2(static_cast<double>(ix) * unit, static_cast<double>(iy) * unit));
      mesh.vertex_refs.push_back(0);
      node_key.push_back(key);
    }
    return *it;
  };
  // Which edges of each leaf have a finer neighbour across (a node at their midpoint), on the
  // executor; the nodes are then numbered in leaf order.
  std::vector<std::array<bool, 4>> finer(used.size());
  for_chunks(executor, used.size(), 1024, [&](std::size_t, std::size_t b, std::size_t e) {
    for (std::size_t u = b; u < e; ++u) {
      const Cell& c = qt.cells[used[u]];
      const std::array<Vec2, 4> p = probes_of(c);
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

  // Metrics at the nodes, then Def 4.19 over the edges of the background triangulation.
  // A node sits where the refinement sampled already (a leaf's corner, edge midpoint or centre),
  // except around cells the 2:1 balance split: take the sample, computed at the same point
  // (qt.origin + i * fine equals qt.origin + (i >> shift) * unit exactly, both scales being powers
  // of two), and evaluate the others.
  std::vector<Metric> metrics(mesh.vertices.size());
  {
    const int shift = kMaxLevel - deepest;
    std::vector<std::uint32_t> missing;
    for (std::uint32_t v = 0; v < node_key.size(); ++v) {
      const std::uint64_t ix = node_key[v] >> 32, iy = node_key[v] & 0xffffffffu;
      if (const Sample* at = sampled.find(((ix << shift) << 32) | (iy << shift))) {
        metrics[v] = at->m;
      } else {
        missing.push_back(v);
      }
    }
    std::vector<Metric> at_missing(missing.size());
    demand_all(missing.size(), [&](std::size_t k) { return mesh.vertices[missing[k]]; }, at_missing);
    for (std::size_t k = 0; k < missing.size(); ++k) metrics[missing[k]] = at_missing[k];
  }
  // Def 4.19 needs the metrics and is serial; the background's point-location index needs its
  // geometry alone: the two run side by side on the executor (the smoothing is 0.8 s of the wall
  // x100 case's spacing, the index of its 190k triangles tens of milliseconds).
  auto smooth = [&] {
    if (o.alpha > 0) {
      // The neighbours of each node (flat: nbr[first[v] .. first[v + 1])), sorted, each once.
      const std::size_t nn = metrics.size();
      std::vector<std::uint32_t> first(nn + 1, 0), nbr;
      {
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
          nbr.insert(nbr.end(), all.begin() + begin, last);
          first[v + 1] = static_cast<std::uint32_t>(nbr.size());
          begin = end;
        }
      }
      auto neighbours = [&](std::uint32_t v) {
        return std::span<const std::uint32_t>(nbr.data() + first[v], first[v + 1] - first[v]);
      };
      std::vector<std::uint8_t> reduced(metrics.size(), 0);
      // e <= m (e's ellipse holds m's: m - e positive semi-definite) leaves intersect(m, e) = m; the
      // test is a few flops, against an eigen-decomposition for the intersection.
      auto holds = [](const Metric& e, const Metric& m) {
        const Metric d = m - e;
        const double tol = 1e-12 * (std::abs(m(0, 0)) + std::abs(m(1, 1)));
        return d(0, 0) >= -tol && d(1, 1) >= -tol && d(0, 0) * d(1, 1) - d(0, 1) * d(0, 1) >= -tol * tol;
      };
      // Each node's radii and axis, kept with its metric, so that Def 4.5's expansion of a neighbour
      // costs a few flops instead of an eigen-decomposition per edge.
      struct Axes {
        double r_major, r_minor;
        Vec2 v;  // the axis of r_minor (the eigenvector of the larger eigenvalue)
      };
      auto axes_of = [](const Metric& m) {
        const SymEigen e = sym_eigen(m);
        return Axes{1.0 / std::sqrt(e.l_min), 1.0 / std::sqrt(e.l_max), e.v_max};
      };
      std::vector<Axes> axes(metrics.size());
      for (std::size_t v = 0; v < metrics.size(); ++v) axes[v] = axes_of(metrics[v]);
      auto expanded = [&](std::uint32_t u, double c) {  // expand(metrics[u], c)
        const Axes& a = axes[u];
        const double along = 1.0 / ((a.r_minor + c) * (a.r_minor + c)), across = 1.0 / ((a.r_major + c) * (a.r_major + c));
        Metric e;
        e(0, 0) = along * a.v.x() * a.v.x() + across * a.v.y() * a.v.y();
        e(1, 1) = along * a.v.y() * a.v.y() + across * a.v.x() * a.v.x();
        e(0, 1) = e(1, 0) = (along - across) * a.v.x() * a.v.y();
        return e;
      };
      auto relax = [&](std::uint32_t v) {
        Metric m = metrics[v];
        for (const std::uint32_t u : neighbours(v)) {
          const Metric e = expanded(u, o.alpha * (mesh.vertices[v] - mesh.vertices[u]).norm());
          if (!holds(e, m)) m = intersect(m, e);
        }
        // Changes at the rounding level of the intersection are not changes: it keeps passes finite.
        if ((m - metrics[v]).norm() > 1e-10 * metrics[v].norm()) {
          metrics[v] = m;
          axes[v] = axes_of(m);
          reduced[v] = 1;
          return true;
        }
        return false;
      };
      // Gauss-Seidel on a worklist: every node once in index order, then the neighbours of each node
      // that changed, first in first out, until nothing changes. The work follows the changes rather
      // than sweeping every node per pass (annulus/wall: 36 sweeps of 24k nodes before). The bound:
      // max_smoothing_passes relaxations per node on average. (Tried and dropped in session 7: a
      // colored worklist, whose colors relax concurrently; on lshape/rotated it took 21 passes
      // against 15 and gave 96.69 % of edges in range against 97.87 %: docs/parallel.md.)
      std::vector<std::uint32_t> work(nn);
      for (std::size_t v = 0; v < nn; ++v) work[v] = static_cast<std::uint32_t>(v);
      std::vector<std::uint8_t> queued(nn, 1);
      std::size_t head = 0, relaxations = 0;
      const std::size_t cap = static_cast<std::size_t>(std::max(o.max_smoothing_passes, 1)) * nn;
      while (head < work.size() && relaxations < cap) {
        const std::uint32_t v = work[head++];
        queued[v] = 0;
        ++relaxations;
        if (relax(v))
          for (const std::uint32_t u : neighbours(v))
            if (!queued[u]) {
              queued[u] = 1;
              work.push_back(u);
            }
        if (head > 4096 && 2 * head > work.size()) {  // drop the consumed front
          work.erase(work.begin(), work.begin() + static_cast<std::ptrdiff_t>(head));
          head = 0;
        }
      }
      const bool pending = head < work.size();
      report_.smoothing_passes = static_cast<int>((relaxations + nn - 1) / std::max<std::size_t>(nn, 1));
      report_.smoothing_converged = !pending;
      report_.smoothed_nodes = static_cast<std::size_t>(std::count(reduced.begin(), reduced.end(), 1));
    }
  };
  BackgroundMeshField::Index index;
  auto build_index = [&] { index = BackgroundMeshField::make_index(mesh, /*conforming=*/true); };
  if (executor) {
    executor->run(2, [&](std::size_t task) { task == 0 ? smooth() : build_index(); });
  } else {
    smooth();
    build_index();
  }

  // The size budget: integral of sqrt(det M) over the background triangles whose centroid is in
  // the domain (midpoint rule on the Def 4.12 value there).
  // Chunks summed in order: the same bits with any executor.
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
  report_.cells = used.size();
  report_.nodes = mesh.vertices.size();
  report_.triangles = mesh.t2v.size();
  report_.metric_area = area;
  report_.estimated_vertices = area * 2.0 / std::sqrt(3.0);
  if (report_.estimated_vertices > o.max_vertices)
    throw BudgetExceeded("the size request needs about " + std::to_string(static_cast<long long>(report_.estimated_vertices)) +
                           " vertices, over the limit of " + std::to_string(static_cast<long long>(o.max_vertices)) +
                           " (raise the vertex limit, or coarsen the metric or hmin)",
                       {domain.source, 0, ""});
  field_ = std::make_unique<BackgroundMeshField>(std::move(mesh), std::move(metrics), MetricInterpolation::kPaper,
                                                 std::move(index));
}

std::string ControlSpacing::describe() const {
  return "control spacing (" + numerical_name_ + ", " + std::to_string(report_.nodes) + " background nodes)";
}

}  // namespace bitemesh
