// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Helpers shared by the core tests: a structured background mesh, error capture, containment.
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>
#include <random>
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

/// The area of a domain, the reference for the validator's area check: the constrained Delaunay
/// triangulation of its own vertices and segments, outside and holes removed, summed exactly as the
/// validator sums a mesh.
inline double domain_area(const Domain& d) {
  const ConstrainedTriangulation ct = constrained_delaunay(d.vertices, d.segments, d.holes, true);
  double area = 0.0;
  for (const auto& t : ct.tri.t2v) {
    const Vec2 u = ct.tri.vertices[t[1]] - ct.tri.vertices[t[0]], v = ct.tri.vertices[t[2]] - ct.tri.vertices[t[0]];
    area += 0.5 * (u.x() * v.y() - u.y() * v.x());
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
inline MeshCheckOptions pipeline_check(const Domain& input, const Result& r, double area_tolerance = 1e-11) {
  MeshCheckOptions co;
  const Domain& d = r.domain;
  for (const auto& s : d.segments) co.segments.push_back({d.vertices[s[0]], d.vertices[s[1]]});
  co.expected_area = domain_area(d);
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

}  // namespace bitemesh::test
