// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Internal to core/: in-place editing of a ConstrainedTriangulation (star walks, edge lookup,
// flips that keep t2t and the constraint flags consistent), shared by the CDT and the metric flips.
// Not installed.

#include <algorithm>
#include <deque>
#include <string>
#include <vector>

#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/error.hpp"

namespace bitemesh::detail {

inline constexpr std::uint32_t kNone = Triangulation::kNone;

// Index arithmetic on one triangle.
inline int next(int i) { return i == 2 ? 0 : i + 1; }
inline int prev(int i) { return i == 0 ? 2 : i - 1; }

class Editor {
 public:
  Editor(ConstrainedTriangulation& ct) : c_(ct), v_(ct.tri.vertices), tv_(ct.tri.t2v), tt_(ct.tri.t2t), tc_(ct.t2c) {
    v2t_.assign(v_.size(), kNone);
    for (std::uint32_t t = 0; t < tv_.size(); ++t)
      for (std::uint32_t w : tv_[t]) v2t_[w] = t;
  }

  // Index in t of its vertex that is neither x nor y.
  int third(std::uint32_t t, std::uint32_t x, std::uint32_t y) const {
    for (int i = 0; i < 3; ++i)
      if (tv_[t][i] != x && tv_[t][i] != y) return i;
    return 0;
  }

  std::size_t triangle_count() const { return tv_.size(); }
  std::uint32_t vertex(std::uint32_t t, int i) const { return tv_[t][i]; }
  std::uint32_t neighbour(std::uint32_t t, int i) const { return tt_[t][i]; }
  bool constrained(std::uint32_t t, int i) const { return tc_[t][i] != 0; }
  const Vec2& point(std::uint32_t v) const { return v_[v]; }

  int index_of(std::uint32_t t, std::uint32_t w) const {
    for (int i = 0; i < 3; ++i)
      if (tv_[t][i] == w) return i;
    return -1;
  }

  // Triangles around vertex a, counter-clockwise (a fan that may be open at the hull).
  void star(std::uint32_t a, std::vector<std::uint32_t>& out) const {
    out.clear();
    const std::uint32_t t0 = v2t_[a];
    if (t0 == kNone) return;
    std::uint32_t t = t0;
    do {
      out.push_back(t);
      t = tt_[t][next(index_of(t, a))];  // across edge (a, v2): the next triangle counter-clockwise
    } while (t != kNone && t != t0);
    if (t == t0) return;
    for (t = tt_[t0][prev(index_of(t0, a))]; t != kNone; t = tt_[t][prev(index_of(t, a))]) out.push_back(t);
  }

  // The triangle and index whose opposite edge is {u, w}, or t = kNone.
  std::pair<std::uint32_t, int> find_edge(std::uint32_t u, std::uint32_t w) {
    star(u, scratch_);
    for (std::uint32_t t : scratch_) {
      const int k = index_of(t, u);
      if (tv_[t][next(k)] == w) return {t, prev(k)};
      if (tv_[t][prev(k)] == w) return {t, next(k)};
    }
    return {kNone, 0};
  }

  void set_constraint(std::uint32_t t, int i) {
    tc_[t][i] = 1;
    const std::uint32_t u = tt_[t][i];
    if (u != kNone)
      for (int j = 0; j < 3; ++j)
        if (tt_[u][j] == t) tc_[u][j] = 1;
  }

  // Flips the edge opposite vertex i of t. Caller ensures the quadrilateral is strictly convex.
  void flip(std::uint32_t t, int i) {
    const std::uint32_t u = tt_[t][i];
    int j = 0;
    while (tt_[u][j] != t) ++j;
    const std::uint32_t a = tv_[t][i], b = tv_[t][next(i)], c = tv_[t][prev(i)], d = tv_[u][j];
    const std::uint32_t n_ab = tt_[t][prev(i)], n_ca = tt_[t][next(i)];
    const std::uint8_t f_ab = tc_[t][prev(i)], f_ca = tc_[t][next(i)];
    // In u = (d, c, b) from index j: (b, d) is opposite c, (d, c) is opposite b.
    const std::uint32_t n_bd = tt_[u][next(j)], n_dc = tt_[u][prev(j)];
    const std::uint8_t f_bd = tc_[u][next(j)], f_dc = tc_[u][prev(j)];
    tv_[t] = {a, b, d};
    tt_[t] = {n_bd, u, n_ab};
    tc_[t] = {f_bd, 0, f_ab};
    tv_[u] = {a, d, c};
    tt_[u] = {n_dc, n_ca, t};
    tc_[u] = {f_dc, f_ca, 0};
    if (n_bd != kNone) replace_neighbour(n_bd, u, t);
    if (n_ca != kNone) replace_neighbour(n_ca, t, u);
    v2t_[a] = t;
    v2t_[b] = t;
    v2t_[d] = t;
    v2t_[c] = u;
    ++c_.flips;
  }

  void replace_neighbour(std::uint32_t n, std::uint32_t from, std::uint32_t to) {
    for (int j = 0; j < 3; ++j)
      if (tt_[n][j] == from) {
        tt_[n][j] = to;
        return;
      }
  }

  // Quadrilateral of the edge opposite vertex i of t is strictly convex (the flip is valid).
  bool flippable(std::uint32_t t, int i) const {
    const std::uint32_t u = tt_[t][i];
    if (u == kNone || tc_[t][i]) return false;
    int j = 0;
    while (tt_[u][j] != t) ++j;
    const Vec2 &a = v_[tv_[t][i]], &b = v_[tv_[t][next(i)]], &c = v_[tv_[t][prev(i)]], &d = v_[tv_[u][j]];
    return orient2d(a, b, d) > 0 && orient2d(a, d, c) > 0;
  }

  // Makes segment (a, b) a union of edges.
  void recover(std::uint32_t a, std::uint32_t b) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pending{{a, b}};
    while (!pending.empty()) {
      const auto [s, e] = pending.back();
      pending.pop_back();
      if (const auto [t, i] = find_edge(s, e); t != kNone) {
        set_constraint(t, i);
        continue;
      }
      // Find the first crossed edge (or a vertex exactly on the segment) around s.
      star(s, scratch_);
      std::uint32_t on_segment = kNone, l = kNone, r = kNone, cur = kNone;
      for (std::uint32_t t : scratch_) {
        const int k = index_of(t, s);
        const std::uint32_t v1 = tv_[t][next(k)], v2 = tv_[t][prev(k)];
        const int o1 = orient2d(v_[s], v_[v1], v_[e]), o2 = orient2d(v_[s], v_[v2], v_[e]);
        if (o1 == 0 && (v_[v1] - v_[s]).dot(v_[e] - v_[s]) > 0) {
          on_segment = v1;
          break;
        }
        if (o1 > 0 && o2 < 0) {
          r = v1;
          l = v2;
          cur = t;
          break;
        }
      }
      if (on_segment != kNone) {
        ++c_.split_segments;
        pending.push_back({on_segment, e});
        pending.push_back({s, on_segment});
        continue;
      }
      if (cur == kNone) throw InternalError("constrained_delaunay: segment " + std::to_string(s) + "-" + std::to_string(e) + " leaves the triangulation");
      // Walk along the segment, collecting the crossed edges, until e or a vertex on the segment.
      std::deque<std::pair<std::uint32_t, std::uint32_t>> crossing{{l, r}};
      std::uint32_t stop = kNone;
      for (;;) {
        // Step from cur across its edge {l, r} into the next triangle along the segment.
        const std::uint32_t u = tt_[cur][third(cur, l, r)];
        if (u == kNone) throw InternalError("constrained_delaunay: segment walk left the triangulation");
        const std::uint32_t w = tv_[u][third(u, l, r)];
        cur = u;
        if (w == e) break;
        const int o = orient2d(v_[s], v_[e], v_[w]);
        if (o == 0) {
          stop = w;
          break;
        }
        if (o > 0) l = w;
        else r = w;
        crossing.push_back({l, r});
      }
      if (stop != kNone) {
        ++c_.split_segments;
        pending.push_back({stop, e});
        pending.push_back({s, stop});
        // The crossings up to `stop` are removed when (s, stop) is recovered.
        continue;
      }
      // Sloan: flip crossing edges whose quadrilateral is convex until none crosses.
      std::size_t guard = 0;
      while (!crossing.empty()) {
        const auto [x, y] = crossing.front();
        crossing.pop_front();
        const auto [t, i] = find_edge(x, y);
        if (tc_[t][i])
          throw InvalidInput("crosses another segment (at the edge between points " + std::to_string(x) + " and " +
                                 std::to_string(y) + ")",
                             {{}, 0, "segment " + std::to_string(s) + "-" + std::to_string(e)});
        if (!flippable(t, i)) {
          crossing.push_back({x, y});
          if (++guard > 100 * (crossing.size() + 10) * (crossing.size() + 10))
            throw InternalError("constrained_delaunay: recovery of a segment did not converge");
          continue;
        }
        flip(t, i);
        // The new diagonal of t = (a, b, d) is (a, d)... opposite b (index 1).
        const std::uint32_t p = tv_[t][0], q = tv_[t][2];
        const int op = orient2d(v_[s], v_[e], v_[p]), oq = orient2d(v_[s], v_[e], v_[q]);
        if (op * oq < 0) crossing.push_back({p, q});
      }
      const auto [t, i] = find_edge(s, e);
      if (t == kNone) throw InternalError("constrained_delaunay: segment recovery failed");
      set_constraint(t, i);
    }
  }

  // Lawson flips over every unconstrained interior edge until all are locally Delaunay.
  void restore_delaunay() {
    std::vector<std::pair<std::uint32_t, int>> queue;
    for (std::uint32_t t = 0; t < tv_.size(); ++t)
      for (int i = 0; i < 3; ++i)
        if (tt_[t][i] != kNone && !tc_[t][i] && t < tt_[t][i]) queue.emplace_back(t, i);
    while (!queue.empty()) {
      auto [t, i] = queue.back();
      queue.pop_back();
      const std::uint32_t u = tt_[t][i];
      if (u == kNone || tc_[t][i]) continue;
      int j = 0;
      while (tt_[u][j] != t) ++j;
      if (incircle(v_[tv_[t][0]], v_[tv_[t][1]], v_[tv_[t][2]], v_[tv_[u][j]]) <= 0) continue;
      if (!flippable(t, i)) continue;
      flip(t, i);
      for (int k = 0; k < 3; ++k) {
        if (k != 1) queue.emplace_back(t, k);
        if (k != 2) queue.emplace_back(u, k);
      }
    }
  }

  // Removes the triangles reachable from the hull across unconstrained edges, and those reachable
  // from the hole seeds.
  void remove_exterior(std::span<const Vec2> holes) {
    std::vector<std::uint8_t> out(tv_.size(), 0);
    std::vector<std::uint32_t> stack;
    for (std::uint32_t t = 0; t < tv_.size(); ++t)
      for (int i = 0; i < 3; ++i)
        if (tt_[t][i] == kNone && !tc_[t][i] && !out[t]) {
          out[t] = 1;
          stack.push_back(t);
        }
    for (const Vec2& h : holes)
      for (std::uint32_t t = 0; t < tv_.size(); ++t) {
        bool inside = true;
        for (int i = 0; i < 3 && inside; ++i) inside = orient2d(v_[tv_[t][next(i)]], v_[tv_[t][prev(i)]], h) >= 0;
        if (inside && !out[t]) {
          out[t] = 1;
          stack.push_back(t);
          break;
        }
      }
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = tt_[t][i];
        if (u != kNone && !tc_[t][i] && !out[u]) {
          out[u] = 1;
          stack.push_back(u);
        }
      }
    }
    std::vector<std::uint32_t> index(tv_.size(), kNone);
    std::uint32_t n = 0;
    for (std::uint32_t t = 0; t < tv_.size(); ++t)
      if (!out[t]) index[t] = n++;
    std::vector<std::array<std::uint32_t, 3>> tv(n), tt(n);
    std::vector<std::array<std::uint8_t, 3>> tc(n);
    for (std::uint32_t t = 0; t < tv_.size(); ++t) {
      if (out[t]) continue;
      tv[index[t]] = tv_[t];
      tc[index[t]] = tc_[t];
      for (int i = 0; i < 3; ++i) tt[index[t]][i] = tt_[t][i] == kNone ? kNone : index[tt_[t][i]];
    }
    tv_.swap(tv);
    tt_.swap(tt);
    tc_.swap(tc);
  }

 private:
  ConstrainedTriangulation& c_;
  const std::vector<Vec2>& v_;
  std::vector<std::array<std::uint32_t, 3>>& tv_;
  std::vector<std::array<std::uint32_t, 3>>& tt_;
  std::vector<std::array<std::uint8_t, 3>>& tc_;
  std::vector<std::uint32_t> v2t_;
  std::vector<std::uint32_t> scratch_;
};

}  // namespace bitemesh::detail
