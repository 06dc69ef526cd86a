// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/fields/hessian_field.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bitemesh {
namespace {

// Vertex-to-vertex adjacency (CSR) from the triangles.
struct Rings {
  std::vector<std::uint32_t> offset, to;
  explicit Rings(const Mesh& m) {
    std::vector<std::vector<std::uint32_t>> nbr(m.vertices.size());
    for (const auto& t : m.t2v)
      for (int e = 0; e < 3; ++e) {
        nbr[t[e]].push_back(t[(e + 1) % 3]);
        nbr[t[(e + 1) % 3]].push_back(t[e]);
      }
    offset.push_back(0);
    for (auto& l : nbr) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
      to.insert(to.end(), l.begin(), l.end());
      offset.push_back(static_cast<std::uint32_t>(to.size()));
    }
  }
};

}  // namespace

std::vector<Metric> recover_hessian(const Mesh& mesh, std::span<const double> u) {
  if (u.size() != mesh.vertices.size())
    throw InvalidInput("the solution has " + std::to_string(u.size()) + " values but the mesh has " +
                           std::to_string(mesh.vertices.size()) + " vertices",
                       {mesh.source, 0, ""});
  for (std::size_t v = 0; v < u.size(); ++v)
    if (!std::isfinite(u[v])) throw InvalidInput("the solution value is not finite", {mesh.source, 0, "vertex " + std::to_string(v + 1)});
  if (mesh.t2v.empty()) throw InvalidInput("the mesh has no triangles", {mesh.source, 0, ""});
  const Rings rings(mesh);
  std::vector<Metric> out(mesh.vertices.size(), Metric::Zero());
  std::vector<std::uint32_t> patch, frontier, next;
  std::vector<std::uint8_t> mark(mesh.vertices.size(), 0);
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v) {
    // Grow the patch ring by ring until the quadratic fit is well posed (or the mesh is exhausted).
    patch.assign(1, v);
    frontier.assign(1, v);
    mark[v] = 1;
    bool solved = false;
    for (int ring = 0; ring < 8 && !solved && !frontier.empty(); ++ring) {
      next.clear();
      for (std::uint32_t w : frontier)
        for (std::uint32_t k = rings.offset[w]; k < rings.offset[w + 1]; ++k)
          if (!mark[rings.to[k]]) {
            mark[rings.to[k]] = 1;
            next.push_back(rings.to[k]);
          }
      patch.insert(patch.end(), next.begin(), next.end());
      frontier.swap(next);
      if (patch.size() < 7) continue;
      // u(x) = c0 + g.d + (1/2) d^T H d with d = (x - x_v) / L: six unknowns.
      const Vec2 xv = mesh.vertices[v];
      double len = 0.0;
      for (std::uint32_t w : patch) len = std::max(len, (mesh.vertices[w] - xv).norm());
      a.resize(static_cast<Eigen::Index>(patch.size()), 6);
      b.resize(static_cast<Eigen::Index>(patch.size()));
      for (std::size_t r = 0; r < patch.size(); ++r) {
        const Vec2 d = (mesh.vertices[patch[r]] - xv) / len;
        a.row(static_cast<Eigen::Index>(r)) << 1.0, d.x(), d.y(), 0.5 * d.x() * d.x(), d.x() * d.y(), 0.5 * d.y() * d.y();
        b(static_cast<Eigen::Index>(r)) = u[patch[r]];
      }
      const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
      if (qr.rank() < 6) continue;  // e.g. all neighbours on two lines: widen the patch
      const Eigen::VectorXd c = qr.solve(b);
      const double s = 1.0 / (len * len);
      out[v] << c(3) * s, c(4) * s, c(4) * s, c(5) * s;
      solved = true;
    }
    for (std::uint32_t w : patch) mark[w] = 0;
    if (!solved)
      throw InvalidInput("cannot fit a quadratic around this vertex: its neighbourhood is degenerate",
                         {mesh.source, 0, "vertex " + std::to_string(v + 1)});
  }
  return out;
}

HessianField::HessianField(Mesh mesh, std::span<const double> u, const HessianOptions& o)
    : HessianField(std::move(mesh), std::vector<std::vector<double>>{std::vector<double>(u.begin(), u.end())}, o) {}

namespace {

// |H| as a metric's eigen-decomposition, eigenvalues kept away from 0 (a linear u has no curvature:
// hmax decides there), relative to the field's largest curvature.
std::vector<SymEigen> absolute_hessian(const std::vector<Metric>& hessian) {
  double largest = 0.0;
  std::vector<SymEigen> abs_h(hessian.size());
  for (std::size_t v = 0; v < hessian.size(); ++v) {
    SymEigen e = sym_eigen(hessian[v]);
    const double a = std::abs(e.l_min), b = std::abs(e.l_max);
    // The eigenvector of the larger |eigenvalue| becomes v_max.
    if (a > b) e.v_max = Vec2(-e.v_max.y(), e.v_max.x());
    e.l_max = std::max(a, b);
    e.l_min = std::min(a, b);
    largest = std::max(largest, e.l_max);
    abs_h[v] = e;
  }
  const double floor = std::max(largest * 1e-12, 1e-300);
  for (auto& e : abs_h) e.l_min = std::max(e.l_min, floor), e.l_max = std::max(e.l_max, floor);
  return abs_h;
}

// The vertex count of the unit mesh of the metrics: (2 / sqrt3) int sqrt(det M), sqrt(det M)
// averaged over each triangle's vertices.
double complexity(const Mesh& mesh, std::span<const double> sqrt_det) {
  double integral = 0.0;
  for (const auto& t : mesh.t2v) {
    const Vec2 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const double area = 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    integral += area * (sqrt_det[t[0]] + sqrt_det[t[1]] + sqrt_det[t[2]]) / 3.0;
  }
  return 2.0 / std::sqrt(3.0) * integral;
}

}  // namespace

HessianField::HessianField(Mesh mesh, const std::vector<std::vector<double>>& fields, const HessianOptions& o) {
  auto bad = [](const std::string& what) { throw InvalidInput(what, {{}, 0, "Hessian metric options"}); };
  if (!(o.error > 0) || !std::isfinite(o.error)) bad("the target error must be positive");
  if (!(o.constant > 0) || !std::isfinite(o.constant)) bad("the constant c must be positive");
  if (!(o.hmin >= 0) || !(o.hmax >= 0) || (o.hmax > 0 && o.hmin > o.hmax)) bad("need 0 <= hmin <= hmax");
  if (!(o.max_anisotropy >= 1)) bad("the maximum anisotropy must be >= 1");
  if (!(o.lp >= 1)) bad("the Lp exponent must be >= 1 (or infinity)");
  if (!(o.target_vertices >= 0) || !std::isfinite(o.target_vertices)) bad("the target vertex count must be >= 0");
  if (fields.empty()) bad("at least one field is needed");

  Vec2 lo = mesh.vertices.empty() ? Vec2(0, 0) : mesh.vertices[0], hi = lo;
  for (const Vec2& p : mesh.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double hmax = o.hmax > 0 ? o.hmax : (hi - lo).norm();
  const std::size_t nv = mesh.vertices.size();

  // Each field's metric, intersected into `joint` in the fields' order (Def 4.9 is not
  // associative, so the order is fixed).
  std::vector<Metric> joint;
  std::vector<double> root(nv);
  for (const std::vector<double>& u : fields) {
    const std::vector<SymEigen> abs_h = absolute_hessian(recover_hessian(mesh, u));
    std::vector<Metric> m(nv);
    if (o.target_vertices > 0) {
      // M = D det(|H|)^(-1/(2p+2)) |H| (p = infinity: D |H|), D such that the unit mesh has the
      // target count.
      const double expo = std::isinf(o.lp) ? 0.0 : -1.0 / (2.0 * o.lp + 2.0);
      std::vector<double> scale(nv);
      for (std::size_t v = 0; v < nv; ++v) {
        const double det = abs_h[v].l_min * abs_h[v].l_max;
        scale[v] = std::pow(det, expo);
        root[v] = scale[v] * std::sqrt(det);
      }
      const double d = o.target_vertices / complexity(mesh, root);
      for (std::size_t v = 0; v < nv; ++v) {
        SymEigen e = abs_h[v];
        e.l_min *= d * scale[v];
        e.l_max *= d * scale[v];
        m[v] = from_sym_eigen(e);
      }
    } else {
      for (std::size_t v = 0; v < nv; ++v) {
        SymEigen e = abs_h[v];
        e.l_min *= o.constant / o.error;
        e.l_max *= o.constant / o.error;
        m[v] = from_sym_eigen(e);
      }
    }
    if (joint.empty()) {
      joint = std::move(m);
    } else {
      for (std::size_t v = 0; v < nv; ++v) joint[v] = intersect(joint[v], m[v]);
    }
  }
  // The intersection of fields normalised one by one asks for more than the target: scaled back
  // (a metric s M has s times the vertices).
  if (o.target_vertices > 0 && fields.size() > 1) {
    for (std::size_t v = 0; v < nv; ++v) root[v] = std::sqrt(std::max(metric_det(joint[v]), 0.0));
    const double s = o.target_vertices / complexity(mesh, root);
    for (Metric& m : joint) m *= s;
  }
  metrics_.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) metrics_[v] = clamp_radii(joint[v], o.hmin, hmax, o.max_anisotropy);
  char buf[200];
  const std::string what = fields.size() == 1 ? "" : std::to_string(fields.size()) + " fields of ";
  if (o.target_vertices > 0)
    std::snprintf(buf, sizeof buf, "Hessian metric of %s%s (L%g normalised to %.0f vertices)", what.c_str(), mesh.source.c_str(),
                  o.lp, o.target_vertices);
  else
    std::snprintf(buf, sizeof buf, "Hessian metric of %s%s (error %g)", what.c_str(), mesh.source.c_str(), o.error);
  description_ = buf;
  field_ = std::make_unique<BackgroundMeshField>(std::move(mesh), metrics_);
}

std::string HessianField::describe() const { return description_; }

}  // namespace bitemesh
