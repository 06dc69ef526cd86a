// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The steps of the ControlSpacing constructor (control_spacing.hpp), each a function of its own
// inputs so that it can be tested alone (tests/core/fields/control_spacing_steps_test.cpp):
//   Demand               the metric asked for at a point: numerical n lfs n size points, clamped
//   refine()             the quadtree, split until the demand is resolved (see the header)
//   balance()            the 2:1 balance of its leaves
//   triangulate_leaves() the conforming triangulation of the leaves: the background mesh
//   node_metrics()       the demand at its nodes (the refinement's samples where it has them)
//   smooth_lipschitz()   Def 4.19 over the background's edges
//   metric_area()        the integral of sqrt(det M) over the domain: the size budget
// Private to core/.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/domain/lfs.hpp"
#include "bitemesh/core/mesh.hpp"
#include "bitemesh/index/box_tree.hpp"
#include "flat_map.hpp"

namespace bitemesh::detail {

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
  Vec2 lo{0, 0}, hi{0, 0};  // the domain's bounding box, inside the root
  std::vector<Cell> cells{Cell{}};

  // The root around the box [lo, hi], made square.
  static Quadtree around(const Vec2& lo, const Vec2& hi);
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
  bool touches_box(const Cell& c) const {
    const Vec2 a = corner(c);
    const double s = cell_size(c.level);
    return a.x() <= hi.x() && a.y() <= hi.y() && a.x() + s >= lo.x() && a.y() + s >= lo.y();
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
  // Points just across the four edges of c (below, right, above, left).
  std::array<Vec2, 4> probes(const Cell& c) const {
    const double s = cell_size(c.level);
    const Vec2 a = corner(c);
    return {a + Vec2(0.25 * s, -0.25 * s), a + Vec2(1.25 * s, 0.25 * s), a + Vec2(0.25 * s, 1.25 * s),
            a + Vec2(-0.25 * s, 0.25 * s)};
  }
  std::size_t leaves() const { return (cells.size() - 1) / 4 * 3 + 1; }
};

// The metric demanded at p: the numerical metric n the geometry metric (lfs / k, and the sizes
// asked for at Domain::size_points), clamped by SpacingOptions.
class Demand {
 public:
  // `reported`: the field whose stages stages_all() measures (null: `numerical`); the control
  // spacing samples a graded copy of the input and reports against the input itself.
  Demand(const Domain& domain, const MetricField* numerical, const SpacingOptions& options, const Executor* executor,
         const MetricField* reported = nullptr);
  Metric at(const Vec2& p) const;
  // out[k] = at(points[k]), concurrently on the executor, the numerical field evaluated a chunk at
  // a time (at_many). The first error in index order reaches the caller whatever the executor.
  void at_all(std::span<const Vec2> points, std::span<Metric> out) const;
  // The demand's stages at each point, for SpacingReport's areas (numerical() must not be null):
  // the reported metric, then intersected with the geometry (lfs, size points), then clamped to
  // [hmin, hmax]. The anisotropy clamp after them gives at() where the reported metric is the
  // numerical one. Concurrent on the executor.
  void stages_all(std::span<const Vec2> points, std::span<Metric> numerical, std::span<Metric> geometric,
                  std::span<Metric> limited) const;
  const std::vector<Vec2>& size_points() const { return size_points_; }
  const MetricField* numerical() const { return numerical_; }

 private:
  Metric geometric(const Vec2& p, const Metric* num) const;  // num n lfs n size points, unclamped
  Metric with(const Vec2& p, const Metric* num) const;
  double size_at(const Vec2& p) const;

  const MetricField* numerical_;
  const MetricField* reported_;
  SpacingOptions o_;
  const Executor* executor_;
  std::unique_ptr<LocalFeatureSize> lfs_;
  std::vector<Vec2> size_points_;
  std::vector<double> sizes_;
  index::BoxTree size_tree_;
};

// A metric sampled by the refinement, with its radii, by integer position at the finest level's
// half-cell resolution.
struct Sample {
  Metric m;
  double r_min, r_max;
};
using Samples = FlatMap<Sample>;

// The key of the sample at fine position (ix, iy), and its point.
inline std::uint64_t sample_key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(ix) << 32) | static_cast<std::uint64_t>(iy);
}
inline double fine_unit(const Quadtree& qt) { return std::ldexp(qt.size, -(kMaxLevel + 1)); }

// The quadtree over the domain's box, split level by level while a cell is coarser than the demand
// asks (control_spacing.hpp), with every metric it sampled. \throws BudgetExceeded past max_cells.
Quadtree refine(const Domain& domain, const Demand& demand, const SpacingOptions& options, Samples& sampled,
                const Executor* executor);

// Splits leaves until every leaf's edge-neighbours are at most one level coarser.
// \throws BudgetExceeded past max_cells (naming `source`).
void balance(Quadtree& qt, const SpacingOptions& options, const std::string& source, const Executor* executor);

// The conforming triangulation of the leaves that touch the domain's box: two triangles per leaf,
// or a fan from its centre where a side has a finer neighbour. Nodes are numbered in leaf order.
struct Background {
  Mesh mesh;
  std::vector<std::uint64_t> node_key;  // of each node: its position in units of the deepest level's half cell
  int deepest = 0;                      // the deepest leaf's level
  std::size_t cells = 0;                // the leaves triangulated
};
Background triangulate_leaves(const Quadtree& qt, const std::string& source, const Executor* executor);

// The demand at the background's nodes: the refinement's sample where one is at the node, else
// evaluated.
std::vector<Metric> node_metrics(const Background& bg, const Samples& sampled, const Demand& demand);

// Def 4.19 on the edges of `mesh`: each node's metric is intersected with its neighbours',
// expanded by alpha times their distance (Def 4.5), on a worklist until nothing changes or the
// relaxations reach max_passes per node. In metric space (SpacingOptions::gradation_space), the
// neighbour's metric divided by (1 + alpha d_M)^2 instead, d_M the edge's length in it.
struct LipschitzSmoothing {
  int passes = 0;            // relaxations per node, rounded up
  bool converged = true;     // false if the bound stopped it
  std::size_t reduced = 0;   // nodes whose metric it reduced
};
LipschitzSmoothing smooth_lipschitz(const Mesh& mesh, std::vector<Metric>& metrics, double alpha, int max_passes,
                                    SpacingOptions::GradationSpace space = SpacingOptions::GradationSpace::kPhysical);

// How closely the background reproduces the demand (SpacingReport::fidelity_*): at each point, the
// demand against `node_metrics` (the nodes' demand, before Def 4.19) interpolated by Def 4.12 in the
// triangle of `field` (the background) that holds it; the error is the largest relative change of
// a radius, over every direction. Concurrent on the executor, the same numbers with any.
struct Fidelity {
  std::size_t samples = 0, within = 0;  // points, and those within `tolerance`
  double worst = 0.0;
  Vec2 worst_at{0.0, 0.0};
};
Fidelity fidelity(const BackgroundMeshField& field, std::span<const Metric> node_metrics, const Demand& demand,
                  std::span<const Vec2> points, double tolerance, const Executor* executor);

// The points fidelity() is measured at: the numerical field's own feature points (a background
// mesh's vertices) inside the domain, at most max_feature of them (evenly strided), and `random`
// points drawn uniformly (a fixed seed) in the domain.
std::vector<Vec2> fidelity_points(const Domain& domain, const MetricField* numerical, std::size_t max_feature,
                                  std::size_t random);

// The integral of sqrt(det M) over the triangles of `mesh` whose centroid is in `domain` (midpoint
// rule on Def 4.12's value there); the same bits with any executor.
double metric_area(const Mesh& mesh, std::span<const Metric> metrics, const Domain& domain, const Executor* executor);

}  // namespace bitemesh::detail
