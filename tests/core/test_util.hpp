// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Helpers shared by the core tests: a structured background mesh, error capture, containment.
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>
#include <random>
#include <stdexcept>
#include <vector>
#include <string>

#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/executor.hpp"
#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/mesh.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/quality/quality.hpp"

namespace bitemesh::test {

/// The area of a domain, the reference for the validator's area check, computed without the
/// mesher's code: the segments chained into loops, each loop's shoelace area, and the loops nested
/// as a domain with holes nests them (depth 0 and every even depth add, odd depths subtract).
/// Throws std::logic_error for what this cannot measure: a vertex on other than two segments, or
/// a loop whose depth disagrees with the hole seeds (an odd-depth loop without a seed inside it,
/// or an even one with one not inside a deeper loop).
inline double domain_area(const Domain& d) {
  const std::size_t nv = d.vertices.size();
  std::vector<std::vector<std::uint32_t>> next(nv);
  for (const auto& s : d.segments) {
    next[s[0]].push_back(s[1]);
    next[s[1]].push_back(s[0]);
  }
  std::vector<std::vector<Vec2>> loops;
  std::vector<bool> seen(nv, false);
  for (std::uint32_t v0 = 0; v0 < nv; ++v0) {
    if (next[v0].empty() || seen[v0]) continue;
    std::vector<Vec2> loop;
    std::uint32_t prev = v0, v = v0;
    do {
      if (next[v].size() != 2) throw std::logic_error("domain_area: vertex " + std::to_string(v) + " is on " +
                                                      std::to_string(next[v].size()) + " segments");
      seen[v] = true;
      loop.push_back(d.vertices[v]);
      const std::uint32_t w = next[v][0] != prev || next[v][0] == next[v][1] ? next[v][0] : next[v][1];
      prev = v;
      v = w;
    } while (v != v0);
    loops.push_back(std::move(loop));
  }
  auto inside = [](const std::vector<Vec2>& poly, const Vec2& p) {  // crossing number
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
      if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
          p.x() < poly[j].x() + (p.y() - poly[j].y()) * (poly[i].x() - poly[j].x()) / (poly[i].y() - poly[j].y()))
        in = !in;
    return in;
  };
  double area = 0.0;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    double twice = 0.0;
    for (std::size_t i = 0, j = loops[l].size() - 1; i < loops[l].size(); j = i++)
      twice += loops[l][j].x() * loops[l][i].y() - loops[l][i].x() * loops[l][j].y();
    std::size_t depth = 0;
    for (std::size_t k = 0; k < loops.size(); ++k)
      if (k != l && inside(loops[k], loops[l][0])) ++depth;
    // A seed directly inside loop l: inside it, and inside no loop that lies inside it.
    bool seeded = false;
    for (const Vec2& h : d.holes) {
      if (!inside(loops[l], h)) continue;
      bool deeper = false;
      for (std::size_t k = 0; k < loops.size(); ++k)
        if (k != l && inside(loops[l], loops[k][0]) && inside(loops[k], h)) deeper = true;
      seeded = seeded || !deeper;
    }
    if (seeded != (depth % 2 == 1))
      throw std::logic_error("domain_area: loop " + std::to_string(l) + " at depth " + std::to_string(depth) +
                             (seeded ? " has a hole seed" : " has no hole seed"));
    area += (depth % 2 == 0 ? 0.5 : -0.5) * std::abs(twice);
  }
  return area;
}

/// Executors for checking that a loop's result does not depend on how its tasks run: the tasks in
/// reverse order on this thread, and on three std::threads taking indices from a counter (the
/// first exception is kept and rethrown, as the Executor contract asks).
class ReverseExecutor final : public Executor {
 public:
  void run(std::size_t n, const std::function<void(std::size_t)>& task) const override {
    for (std::size_t i = n; i-- > 0;) task(i);
  }
};
class ThreadExecutor final : public Executor {
 public:
  void run(std::size_t n, const std::function<void(std::size_t)>& task) const override {
    std::atomic<std::size_t> next{0};
    std::mutex m;
    std::exception_ptr failed;
    auto worker = [&] {
      for (std::size_t i = next++; i < n; i = next++) try {
          task(i);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(m);
          if (!failed) failed = std::current_exception();
        }
    };
    std::thread a(worker), b(worker), c(worker);
    a.join(), b.join(), c.join();
    if (failed) std::rethrow_exception(failed);
  }
};

/// One unique edge of a mesh, a < b, with its metric length.
struct MeshEdge {
  std::uint32_t a, b;
  double length;
};

/// The metric length (Def 4.1) of every unique edge of `mesh`, from the field at its ends: what
/// measure_quality() sums (it keeps no per-edge array).
inline std::vector<MeshEdge> edge_lengths(const Mesh& mesh, const MetricField& field) {
  std::vector<MeshEdge> out;
  for (const auto& [a, b] : unique_edges(mesh.vertices.size(), mesh.t2v))
    out.push_back({a, b, edge_length(mesh.vertices[a], field.at(mesh.vertices[a]), mesh.vertices[b], field.at(mesh.vertices[b]))});
  return out;
}

/// The same in the control spacing that generate(input, metric, options) followed, rebuilt from the
/// domain it meshed (the spacing is a deterministic function of it).
inline std::vector<MeshEdge> spacing_edge_lengths(const Result& r, const MetricField& metric, const Options& o = {}) {
  const ControlSpacing spacing(r.domain, &metric, o.spacing);
  return edge_lengths(r.mesh, spacing);
}

/// The validator's options for a mesh that generate() made of `input`: the segments of the domain
/// it meshed (the input merged and resampled: Result::domain) as unions of edges, that domain's
/// exact area, the mesh boundary within the Hausdorff tolerance of the input polyline, and the
/// vertices of the meshed domain (the chords' ends) on it (issue 10). Edge protection may still
/// put points on a chord between its ends, where the final spacing asks for more than the
/// resampling did: those lie within the tolerance, not on the polyline.
/// `any_domain`: a domain that domain_area() cannot measure (a fuzzed one, with inner segments)
/// skips the area check instead of throwing.
inline MeshCheckOptions pipeline_check(const Domain& input, const Result& r, double area_tolerance = 1e-11,
                                       bool any_domain = false) {
  MeshCheckOptions co;
  const Domain& d = r.domain;
  for (const auto& s : d.segments) co.segments.push_back({d.vertices[s[0]], d.vertices[s[1]]});
  try {
    co.expected_area = domain_area(d);
  } catch (const std::logic_error&) {
    if (!any_domain) throw;
  }
  co.area_tolerance = area_tolerance;
  for (const auto& s : input.segments) co.polyline.push_back({input.vertices[s[0]], input.vertices[s[1]]});
  co.hausdorff = r.curves.applied ? r.curves.hausdorff : 0.0;
  std::vector<bool> on(d.vertices.size(), false);
  for (const auto& s : d.segments) on[s[0]] = on[s[1]] = true;
  for (std::size_t v = 0; v < d.vertices.size(); ++v)
    if (on[v]) co.on_polyline.push_back(d.vertices[v]);
  return co;
}

/// The boundary of [0,1]^2 with n points to a side, counter-clockwise from the origin: point
/// side * n + k is k/n of the way along side `side` (0 bottom, 1 right, 2 top, 3 left).
inline std::vector<Vec2> fine_square_points(int n) {
  std::vector<Vec2> v;
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < n; ++k) {
      const double t = double(k) / n;
      v.push_back(side == 0 ? Vec2(t, 0) : side == 1 ? Vec2(1, t) : side == 2 ? Vec2(1 - t, 1) : Vec2(0, 1 - t));
    }
  return v;
}

/// [0,1]^2 as an n x n grid of squares split into two triangles each (counter-clockwise), with the
/// interior vertices jittered by up to `jitter` of a cell.
inline Mesh grid_mesh(int n, double jitter = 0.0, unsigned seed = 1) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  Mesh m;
  m.source = "grid";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      Vec2 p(double(i) / n, double(j) / n);
      if (jitter > 0 && i > 0 && i < n && j > 0 && j < n) p += Vec2(u(g), u(g)) / n;
      m.vertices.push_back(p);
      m.vertex_refs.push_back(0);
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.t2v.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.t2v.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  m.triangle_refs.assign(m.t2v.size(), 0);
  return m;
}

/// The message of the InvalidInput that f throws, or "" if it throws none.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

/// Largest x^T M x over `samples` points of the boundary of the ellipse of `inner`: at most 1 when
/// that ellipse lies inside the ellipse of M.
inline double max_on_boundary(const Metric& inner, const Metric& m, int samples = 256) {
  const Metric w = metric_inv_sqrt(inner);
  double worst = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double t = 2 * M_PI * k / samples;
    const Vec2 x = w * Vec2(std::cos(t), std::sin(t));
    worst = std::max(worst, x.dot(m * x));
  }
  return worst;
}

/// The unit square with the square [0.3, 0.7]^2 inside it as an internal boundary (markers 1 and
/// 2), and a region point on each side: tag 11 outside the inner square, 22 inside it.
inline Domain two_regions_domain() {
  Domain d;
  d.source = "two regions";
  d.vertices = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.3, 0.3}, {0.7, 0.3}, {0.7, 0.7}, {0.3, 0.7}};
  d.segments = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}};
  d.vertex_markers.assign(8, 0);
  d.segment_markers = {1, 1, 1, 1, 2, 2, 2, 2};
  d.regions = {{{0.1, 0.1}, 11, -1.0}, {{0.5, 0.5}, 22, -1.0}};
  return d;
}

}  // namespace bitemesh::test
