// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/biting/biter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/index/box_tree.hpp"
#include "biting/candidate_queue.hpp"

namespace bitemesh {
namespace {

using detail::Candidate;
using detail::CandidateQueue;

constexpr double kTurn = 4.0;  // a full turn of pseudo-angle (ellipse.hpp)
// A candidate this deep inside an earlier ellipse (in level, 1 on the boundary) is covered. Front
// vertices sit on two boundaries, so their level is 1 to rounding.
constexpr double kPackingTolerance = 1e-10;
constexpr std::int32_t kNoEnd = std::numeric_limits<std::int32_t>::min();


// A live arc of an ellipse boundary: pseudo-angles t0 < t1 <= t0 + 4 (t0 in [0, 4)) of the unit
// circle the ellipse comes from (see ellipse.hpp: the angles' order without trigonometry). An end is the
// ellipse whose boundary cuts it there (>= 0), a segment (-1 - id), or kNoEnd (a whole ellipse).
struct Arc {
  double t0, t1;
  std::int32_t end0, end1;
};

// A breakpoint on an ellipse boundary: its pseudo-angle and what cuts there.
struct Break {
  double t;
  std::int32_t other;
};

// The box around x with half extents h.
index::Box box_around(const Vec2& x, const Vec2& h) { return {{x.x() - h.x(), x.y() - h.y()}, {x.x() + h.x(), x.y() + h.y()}}; }

bool is_flagged(std::span<const std::uint8_t> flags, std::int32_t s) {
  return s >= 0 && static_cast<std::size_t>(s) < flags.size() && flags[static_cast<std::size_t>(s)] != 0;
}

double level(const Vec2& c, const Metric& a, const Vec2& p) {
  const Vec2 d = p - c;
  return d.dot(a * d);
}

// The biter's working state. One per call to bite(): no state outlives it.
class Biter {
 public:
  Biter(const Domain& domain, const MetricField& spacing, const BiteOptions& options, const BiteConstraints& constraints = {},
        std::span<const std::uint8_t> dense_segments = {})
      : domain_(domain), spacing_(spacing), o_(options), constraints_(constraints), dense_(dense_segments), interior_(domain) {
    std::vector<index::Box> boxes(domain.segments.size());
    for (std::size_t s = 0; s < boxes.size(); ++s) {
      const Vec2 &p = domain.vertices[domain.segments[s][0]], &q = domain.vertices[domain.segments[s][1]];
      boxes[s] = index::Box::spanning(p.x(), p.y(), q.x(), q.y());
    }
    segment_tree_ = index::BoxTree(boxes);
  }

  Packing run();
  Packing protect_only();

 private:
  // --- the packing and the front ---
  std::size_t add_point(const Vec2& x, const Metric& m, double scale, PointKind kind, std::int32_t entity);
  // Bites ellipse n: clips the front, builds n's arcs. near_ready: near_ already holds the
  // ellipses whose boxes meet n's (the candidate's coverage query made it).
  void insert(std::uint32_t n, bool near_ready = false);
  void clip(std::uint32_t k, std::uint32_t n, const EllipseIntersection& cut);
  void set_arcs(std::uint32_t k, std::span<const Arc> arcs);
  void push_ends(std::uint32_t k);
  Vec2 arc_point(std::uint32_t k, double t) const {
    return centre(k) + w_[k] * pseudo_angle_direction(t);
  }
  const Vec2& centre(std::uint32_t k) const { return pack_.points[k]; }
  index::Box box_of(std::uint32_t k) const;
  double key(std::uint32_t e, std::int32_t other) const;
  Metric metric_at(const Vec2& p);
  // Whether x is inside an ellipse of `near`, which must hold every ellipse whose box contains x.
  bool covered(const Vec2& x, std::span<const std::uint32_t> near) const;

  // --- protection ---
  void check_options() const;
  void protect_boundary(std::span<const FixedPoint> fixed);
  void take_given_boundary(std::span<const FixedPoint> fixed);
  void check_fixed(const FixedPoint& fp, std::size_t f) const;
  void walk_segment(std::size_t s, std::vector<Vec2>& out);
  bool crowded(const Vec2& p, const Metric& m, std::uint32_t exempt_a, std::uint32_t exempt_b);
  void find_sharp_corners();
  double interior_scale(const Metric& m, std::uint32_t e, std::int32_t other) const;
  bool in_sharp_wedge(const Vec2& p);
  void finish_chains();

  const Domain& domain_;
  const MetricField& spacing_;
  BiteOptions o_;
  BiteConstraints constraints_;
  std::span<const std::uint8_t> dense_;  // protect_boundary()'s dense segments
  // The domain's corners that are sharp in the metric (find_sharp_corners): position, metric, and
  // the reach of the wedge, squared, in the corner's metric.
  struct SharpCorner {
    Vec2 at;
    Metric m;
    double reach2;
  };
  std::vector<SharpCorner> sharp_;
  index::BoxTree sharp_tree_;  // their reach's boxes
  DomainInterior interior_;
  index::BoxTree segment_tree_;
  index::BoxTree tree_;      // biting ellipses
  index::BoxTree boundary_;  // edge protection: full c_b ellipses of the boundary points
  Packing pack_;
  std::vector<Metric> a_, w_;  // ellipse matrices and their inverse square roots
  std::vector<std::uint32_t> arc_begin_, version_;
  std::vector<std::uint16_t> arc_count_;
  std::vector<Arc> arcs_;
  CandidateQueue queue_{o_.rule == CandidateRule::kLayer};
  std::uint64_t seq_ = 0;
  bool pushing_ = false;
  std::vector<std::int32_t> vertex_point_;
  std::uint32_t metric_hint_ = MetricField::kNoHint;  // consecutive evaluations are near (at_near)
  // Scratch buffers, reused so that a bite allocates nothing once they have grown.
  std::vector<std::uint32_t> near_, near_segments_;
  std::vector<Break> breaks_;
  std::vector<Arc> scratch_arcs_;
  std::vector<double> cuts_;
};

index::Box Biter::box_of(std::uint32_t k) const {
  return box_around(centre(k), ellipse_half_extents(a_[k]));
}

bool Biter::covered(const Vec2& x, std::span<const std::uint32_t> near) const {
  for (const std::uint32_t k : near)
    if (level(centre(k), a_[k], x) < 1.0 - kPackingTolerance) return true;
  return false;
}

Metric Biter::metric_at(const Vec2& p) {
  ++pack_.stats.metric_evaluations;
  const Metric m = spacing_.at_near(p, metric_hint_);
  if (!is_valid_metric(m))
    validate_metric(m, {domain_.source, 0, "spacing at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")"});
  return m;
}

std::size_t Biter::add_point(const Vec2& x, const Metric& m, double scale, PointKind kind, std::int32_t entity) {
  if (pack_.points.size() >= o_.max_points)
    throw BudgetExceeded("biting needs more than " + std::to_string(o_.max_points) +
                             " points (raise the point limit, or coarsen the metric)",
                         {domain_.source, 0, ""});
  pack_.points.push_back(x);
  pack_.metrics.push_back(m);
  pack_.scale.push_back(scale);
  pack_.kind.push_back(kind);
  pack_.entity.push_back(entity);
  return pack_.points.size() - 1;
}

double Biter::key(std::uint32_t e, std::int32_t other) const {
  if (o_.rule == CandidateRule::kLayer) return other >= 0 ? std::max<double>(e, other) : e;
  // kClosestPair: metric distance between the two centres in units of the biting radius; a front
  // vertex on a segment counts as a perfect pair.
  if (other < 0) return 1.0;
  const auto j = static_cast<std::uint32_t>(other);
  return 0.5 * (std::sqrt(level(centre(e), a_[e], centre(j))) + std::sqrt(level(centre(j), a_[j], centre(e))));
}

void Biter::push_ends(std::uint32_t k) {
  for (std::uint32_t i = 0; i < arc_count_[k]; ++i) {
    const Arc& arc = arcs_[arc_begin_[k] + i];
    if (arc.end0 != kNoEnd) queue_.push({key(k, arc.end0), seq_++, k, version_[k], arc.end0, arc.t0});
    if (arc.end1 != kNoEnd) queue_.push({key(k, arc.end1), seq_++, k, version_[k], arc.end1, arc.t1});
    pack_.stats.candidates += (arc.end0 != kNoEnd) + (arc.end1 != kNoEnd);
  }
}

void Biter::set_arcs(std::uint32_t k, std::span<const Arc> arcs) {
  if (arcs.size() > std::numeric_limits<std::uint16_t>::max())
    throw InternalError("biter: an ellipse boundary was cut into more than 65535 arcs");
  if (arcs.size() > arc_count_[k]) {  // does not fit in place: append (the old slots are dropped)
    arc_begin_[k] = static_cast<std::uint32_t>(arcs_.size());
    arcs_.insert(arcs_.end(), arcs.begin(), arcs.end());
  } else {
    std::copy(arcs.begin(), arcs.end(), arcs_.begin() + arc_begin_[k]);
  }
  arc_count_[k] = static_cast<std::uint16_t>(arcs.size());
  ++version_[k];
  if (pushing_) push_ends(k);
}

// Removes from the live arcs of k the part inside ellipse n, whose boundary crosses k's at the
// angles of `cut` (on k).
void Biter::clip(std::uint32_t k, std::uint32_t n, const EllipseIntersection& cut) {
  const Vec2& cn = centre(n);
  const Metric& an = a_[n];
  scratch_arcs_.clear();
  bool changed = false;
  for (std::uint32_t i = 0; i < arc_count_[k]; ++i) {
    Arc arc = arcs_[arc_begin_[k] + i];
    cuts_.clear();
    for (std::size_t c = 0; c < cut.count; ++c) {
      if (cut.tangent[c]) continue;
      double t = pseudo_angle(cut.frame[c]);
      if (t < arc.t0) t += kTurn;
      if (t > arc.t0 && t < arc.t1) cuts_.push_back(t);
    }
    if (arc.end0 == kNoEnd && !cuts_.empty()) {  // a whole ellipse: start it at the first cut
      std::sort(cuts_.begin(), cuts_.end());
      const double start = cuts_.front();
      arc = {start, start + kTurn, static_cast<std::int32_t>(n), static_cast<std::int32_t>(n)};
      cuts_.erase(cuts_.begin());
      changed = true;
    }
    std::sort(cuts_.begin(), cuts_.end());
    double lo = arc.t0;
    std::int32_t lo_end = arc.end0;
    for (std::size_t c = 0; c <= cuts_.size(); ++c) {
      const double hi = c < cuts_.size() ? cuts_[c] : arc.t1;
      const std::int32_t hi_end = c < cuts_.size() ? static_cast<std::int32_t>(n) : arc.end1;
      const bool covered = level(cn, an, arc_point(k, 0.5 * (lo + hi))) < 1.0;
      if (covered) {
        changed = true;
      } else if (!scratch_arcs_.empty() && lo_end == static_cast<std::int32_t>(n) &&
                 scratch_arcs_.back().t1 == lo && scratch_arcs_.back().end1 == static_cast<std::int32_t>(n)) {
        // Both sides of a crossing of n are outside n (a rounding artefact): join them.
        scratch_arcs_.back().t1 = hi;
        scratch_arcs_.back().end1 = hi_end;
      } else {
        scratch_arcs_.push_back({lo, hi, lo_end, hi_end});
      }
      lo = hi;
      lo_end = hi_end;
    }
  }
  if (!changed) return;
  for (Arc& arc : scratch_arcs_) {  // keep t0 in [0, 4)
    const double t0 = wrap_pseudo_angle(arc.t0);
    arc.t1 += t0 - arc.t0;
    arc.t0 = t0;
  }
  set_arcs(k, scratch_arcs_);
}

void Biter::insert(std::uint32_t n, bool near_ready) {
  const Vec2 cn = centre(n);
  const Metric& an = a_[n];
  const Metric sn = metric_sqrt(an);
  const index::Box box = box_of(n);
  if (!near_ready) {
    near_.clear();
    tree_.query_box(box, near_);
  }
  pack_.stats.tree_queries += 2;
  pack_.stats.neighbours += near_.size();
  breaks_.clear();
  const Ellipse en{cn, an};
  for (const std::uint32_t k : near_) {
    if (arc_count_[k] == 0) continue;  // dead: its crossings with n are covered (see the header)
    const Ellipse ek{centre(k), a_[k]};
    const EllipseIntersection cut = intersect_ellipses(ek, w_[k], en);
    ++pack_.stats.intersections;
    if (cut.coincident) continue;
    if (cut.count == 0) {
      // Nested or apart: k's arcs are inside n (all covered) or untouched.
      const Arc& first = arcs_[arc_begin_[k]];
      if (level(cn, an, arc_point(k, 0.5 * (first.t0 + first.t1))) < 1.0) set_arcs(k, {});
      continue;
    }
    clip(k, n, cut);
    for (std::size_t c = 0; c < cut.count; ++c) {
      if (cut.tangent[c]) continue;
      const Vec2 u = sn * (cut.points[c] - cn);
      breaks_.push_back({pseudo_angle(u), static_cast<std::int32_t>(k)});
    }
  }
  near_segments_.clear();
  segment_tree_.query_box(box, near_segments_);
  for (const std::uint32_t s : near_segments_) {
    const Vec2 &p = domain_.vertices[domain_.segments[s][0]], &q = domain_.vertices[domain_.segments[s][1]];
    const SegmentIntersection hit = intersect_ellipse_segment(en, p, q);
    if (hit.count == 1 && level(cn, an, p) >= 1.0 && level(cn, an, q) >= 1.0) continue;  // tangent
    for (std::size_t c = 0; c < hit.count; ++c) {
      const Vec2 u = sn * (p + hit.s[c] * (q - p) - cn);
      breaks_.push_back({pseudo_angle(u), -1 - static_cast<std::int32_t>(s)});
    }
  }
  // n's own arcs: the pieces between breakpoints that are outside every neighbour and in the domain.
  const Metric& wn = w_[n];
  // A piece between the crossings of k0 and k1 that is covered is most often covered by one of
  // them, so they are asked first (ids < 0 are segments or none): the answer is the same, in a
  // fraction of the level tests (16.6 neighbours per point on a constant metric, most of them dead).
  // With no segment near, the ellipse is inside the domain or outside it whole. Only a fixed point
  // can be outside (a neighbouring subregion's protection): it is an obstacle, and its arcs are
  // no front (naca0012 --metric iso --parts 5 once bit outwards from one until memory ran out).
  const bool outside =
      near_segments_.empty() && pack_.kind[n] == PointKind::kFixed && interior_.classify(cn) == 0;
  auto live = [&](double t, std::int32_t k0, std::int32_t k1) {
    const Vec2 p = cn + wn * pseudo_angle_direction(t);
    for (const std::int32_t end : {k0, k1}) {
      const auto k = static_cast<std::uint32_t>(end);
      if (end >= 0 && k != n && level(centre(k), a_[k], p) < 1.0) return false;
    }
    for (const std::uint32_t k : near_)
      if (k != n && level(centre(k), a_[k], p) < 1.0) return false;
    return near_segments_.empty() ? !outside : interior_.classify(p) != 0;
  };
  scratch_arcs_.clear();
  if (breaks_.empty()) {
    if (live(0.0, -1, -1)) scratch_arcs_.push_back({0.0, kTurn, kNoEnd, kNoEnd});
  } else {
    std::sort(breaks_.begin(), breaks_.end(), [](const Break& x, const Break& y) {
      return x.t != y.t ? x.t < y.t : x.other < y.other;
    });
    const std::size_t m = breaks_.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Break& b0 = breaks_[i];
      const Break& b1 = breaks_[(i + 1) % m];
      const double t0 = b0.t, t1 = i + 1 < m ? b1.t : b1.t + kTurn;
      if (!(t1 - t0 > 1e-13) || !live(0.5 * (t0 + t1), b0.other, b1.other)) continue;
      if (!scratch_arcs_.empty() && scratch_arcs_.back().t1 == t0 && b0.other >= 0) {
        scratch_arcs_.back().t1 = t1;  // a crossing with both sides live: rounding; join
        scratch_arcs_.back().end1 = b1.other;
      } else {
        scratch_arcs_.push_back({t0, t1, b0.other, b1.other});
      }
    }
    // Join the last piece to the first across angle 0 when they meet at an ellipse crossing.
    if (scratch_arcs_.size() > 1 && scratch_arcs_.back().t1 == scratch_arcs_.front().t0 + kTurn &&
        scratch_arcs_.front().end0 >= 0) {
      scratch_arcs_.back().t1 = scratch_arcs_.front().t1 + kTurn;
      scratch_arcs_.back().end1 = scratch_arcs_.front().end1;
      scratch_arcs_.erase(scratch_arcs_.begin());
      for (Arc& arc : scratch_arcs_) {
        const double t0 = wrap_pseudo_angle(arc.t0);
        arc.t1 += t0 - arc.t0;
        arc.t0 = t0;
      }
    }
  }
  arc_begin_[n] = static_cast<std::uint32_t>(arcs_.size());
  arc_count_[n] = 0;
  set_arcs(n, scratch_arcs_);
  tree_.insert(n, box);
}

// Samples the metric length density along segment s and returns the balanced protection points
// strictly between its ends.
void Biter::walk_segment(std::size_t s, std::vector<Vec2>& out) {
  out.clear();
  const Vec2 &p = domain_.vertices[domain_.segments[s][0]], &q = domain_.vertices[domain_.segments[s][1]];
  const Vec2 v = q - p;
  auto density = [&](double u) {
    const Metric m = metric_at(p + u * v);
    return std::sqrt(v.dot(m * v));
  };
  // March in steps of a quarter metric unit, halving where the density changes by more than 1.5x.
  std::vector<double> us{0.0}, lams{0.0};
  double u = 0.0, rho = density(0.0), lam = 0.0;
  const std::size_t cap = 8 * o_.max_points + 64;
  while (u < 1.0) {
    double du = std::min(0.25 / rho, 1.0 - u);
    double rho1 = density(std::min(1.0, u + du));
    while ((rho1 > 1.5 * rho || rho1 * 1.5 < rho) && du > 1e-12) {
      du *= 0.5;
      rho1 = density(u + du);
    }
    lam += 0.5 * (rho + rho1) * du;
    u = u + du >= 1.0 - 1e-15 ? 1.0 : u + du;
    rho = rho1;
    us.push_back(u);
    lams.push_back(lam);
    if (us.size() > cap)
      throw BudgetExceeded("edge protection of segment " + std::to_string(s) + " needs more than " +
                               std::to_string(o_.max_points) + " points",
                           domain_.segment_location(s));
  }
  const double x = lam / o_.boundary_length;
  std::size_t n = static_cast<std::size_t>(std::floor(x));
  if (n == 0 || x * x > static_cast<double>(n) * static_cast<double>(n + 1)) ++n;  // nearest in ratio
  if (n > o_.max_points)
    throw BudgetExceeded("edge protection of segment " + std::to_string(s) + " needs more than " +
                             std::to_string(o_.max_points) + " points",
                         domain_.segment_location(s));
  std::size_t j = 1;
  for (std::size_t i = 1; i < n; ++i) {
    const double target = lam * static_cast<double>(i) / static_cast<double>(n);
    while (lams[j] < target) ++j;
    const double f = (target - lams[j - 1]) / (lams[j] - lams[j - 1]);
    out.push_back(p + (us[j - 1] + f * (us[j] - us[j - 1])) * v);
  }
}

// Would a boundary point at p (metric m) sit inside the full c_b ellipse of a boundary point other
// than the two exempt ones, or hold one inside its own?
bool Biter::crowded(const Vec2& p, const Metric& m, std::uint32_t exempt_a, std::uint32_t exempt_b) {
  const Metric a = m / (o_.c_b * o_.c_b);
  near_.clear();
  boundary_.query_box(box_around(p, ellipse_half_extents(m, o_.c_b)), near_);
  ++pack_.stats.tree_queries;
  for (const std::uint32_t j : near_) {
    if (j == exempt_a || j == exempt_b) continue;
    const double cj = pack_.kind[j] == PointKind::kFixed ? pack_.scale[j] : o_.c_b;
    if (level(p, a, centre(j)) < 1.0 || level(centre(j), pack_.metrics[j] / (cj * cj), p) < 1.0) return true;
  }
  return false;
}

void Biter::protect_boundary(std::span<const FixedPoint> fixed) {
  auto add_boundary = [&](std::size_t i) {
    const double c = pack_.kind[i] == PointKind::kFixed ? pack_.scale[i] : o_.c_b;
    boundary_.insert(static_cast<std::uint32_t>(i), box_around(pack_.points[i], ellipse_half_extents(pack_.metrics[i], c)));
  };
  for (std::size_t f = 0; f < fixed.size(); ++f) {
    const FixedPoint& fp = fixed[f];
    check_fixed(fp, f);
    add_boundary(add_point(fp.x, fp.m, fp.scale, PointKind::kFixed, fp.segment));
  }
  pack_.stats.fixed = fixed.size();
  // Step 3: vertex protection.
  std::vector<bool> on_segment(domain_.vertices.size(), false);
  for (const auto& s : domain_.segments) on_segment[s[0]] = on_segment[s[1]] = true;
  vertex_point_.assign(domain_.vertices.size(), -1);
  for (std::size_t v = 0; v < domain_.vertices.size(); ++v) {
    const Vec2& x = domain_.vertices[v];
    if (!on_segment[v] && interior_.classify(x) == 0) continue;  // a loose vertex outside the domain
    vertex_point_[v] = static_cast<std::int32_t>(pack_.points.size());
    add_boundary(add_point(x, metric_at(x), o_.c_b, PointKind::kVertex, static_cast<std::int32_t>(v)));
    ++pack_.stats.vertices;
  }
  // Step 4: edge protection.
  find_sharp_corners();
  std::vector<Vec2> walk;
  for (std::size_t s = 0; s < domain_.segments.size(); ++s) {
    if (domain_.segment_required(s)) continue;  // kept whole: its end vertices alone
    walk_segment(s, walk);
    auto prev = static_cast<std::uint32_t>(vertex_point_[domain_.segments[s][0]]);
    const auto end = static_cast<std::uint32_t>(vertex_point_[domain_.segments[s][1]]);
    for (std::size_t i = 0; i < walk.size(); ++i) {
      const Metric m = metric_at(walk[i]);
      const std::uint32_t exempt = i + 1 == walk.size() ? end : prev;
      if (!is_flagged(dense_, static_cast<std::int32_t>(s)) && !in_sharp_wedge(walk[i]) &&
          crowded(walk[i], m, prev, exempt)) {
        ++pack_.stats.rejected_boundary;
        continue;
      }
      prev = static_cast<std::uint32_t>(add_point(walk[i], m, o_.c_b, PointKind::kSegment, static_cast<std::int32_t>(s)));
      add_boundary(prev);
      ++pack_.stats.segment_points;
    }
  }
  // Scales: no boundary point inside another's ellipse.
  for (std::size_t i = 0; i < pack_.points.size(); ++i) {
    if (pack_.kind[i] == PointKind::kFixed) continue;
    const Vec2& x = pack_.points[i];
    near_.clear();
    boundary_.query_box(box_around(x, ellipse_half_extents(pack_.metrics[i], o_.c_b)), near_);
    double c = o_.c_b;
    for (const std::uint32_t j : near_)
      if (j != i) c = std::min(c, std::sqrt(level(x, pack_.metrics[i], pack_.points[j])));
    if (c < o_.c_b) ++pack_.stats.shrunk_boundary;
    pack_.scale[i] = c;
  }
  boundary_ = index::BoxTree();
}

// A corner whose wedge (the side inside the domain) is narrower than 60 degrees in the corner's
// metric: there the two sides are within a unit of each other out to 1 / (2 sin(theta / 2)) from
// the corner, and edge protection would drop the points of one side that fall inside the other's
// ellipses. Its triangles would then be a fan from one side's last point to the other's points
// (the unit square under a 1:25 metric rotated by 30 degrees: Q 0.021 at its two 5.3 degree
// corners). Both sides keep their points inside that reach instead; the scales below shrink so
// that the packing holds, and the triangles zig-zag across the wedge, the first one the isosceles
// triangle of the corner, whose Q(theta) no triangle there can beat (issue 22).
void Biter::find_sharp_corners() {
  sharp_.clear();
  std::vector<std::array<std::int64_t, 2>> ends(domain_.vertices.size(), {-1, -1});
  for (const auto& s : domain_.segments)
    for (int e = 0; e < 2; ++e) {
      auto& slot = ends[s[e]];
      const std::int64_t other = s[1 - e];
      if (slot[0] < 0) slot[0] = other;
      else if (slot[1] < 0) slot[1] = other;
      else slot = {-2, -2};  // a junction: no wedge
    }
  for (std::size_t v = 0; v < ends.size(); ++v) {
    if (ends[v][0] < 0 || ends[v][1] < 0 || vertex_point_[v] < 0) continue;
    const Vec2& x = domain_.vertices[v];
    const Vec2 u = (domain_.vertices[static_cast<std::size_t>(ends[v][0])] - x).normalized();
    const Vec2 w = (domain_.vertices[static_cast<std::size_t>(ends[v][1])] - x).normalized();
    const Metric& m = pack_.metrics[static_cast<std::size_t>(vertex_point_[v])];
    const double cos_m = u.dot(m * w) / std::sqrt(u.dot(m * u) * w.dot(m * w));
    if (!(cos_m > 0.5)) continue;  // 60 degrees or more in the metric (or a straight angle)
    // The narrow side must be the domain's: a point on its bisector, well inside the wedge.
    const Vec2 bis = u + w;
    if (!(bis.norm() > 0.0)) continue;
    const double near = 1e-3 * std::min((domain_.vertices[static_cast<std::size_t>(ends[v][0])] - x).norm(),
                                        (domain_.vertices[static_cast<std::size_t>(ends[v][1])] - x).norm());
    if (interior_.classify(x + near * bis.normalized()) != 1) continue;
    const double theta = std::acos(std::min(1.0, cos_m));
    const double reach = 1.0 / (2.0 * std::sin(0.5 * theta)) + 1.0;
    sharp_.push_back({x, m, reach * reach});
  }
  std::vector<index::Box> boxes;
  for (const SharpCorner& c : sharp_) boxes.push_back(box_around(c.at, ellipse_half_extents(c.m, std::sqrt(c.reach2))));
  sharp_tree_ = index::BoxTree(boxes);
}

bool Biter::in_sharp_wedge(const Vec2& p) {
  if (sharp_.empty()) return false;
  near_.clear();
  sharp_tree_.query_point(p.x(), p.y(), near_);
  for (const std::uint32_t k : near_)
    if (level(sharp_[k].at, sharp_[k].m, p) < sharp_[k].reach2) return true;
  return false;
}

// BiteOptions::c_uniform: the radius from how far the parents' metrics are from m.
double Biter::interior_scale(const Metric& m, std::uint32_t e, std::int32_t other) const {
  if (o_.c_uniform <= o_.c_b) return o_.c_b;
  const Metric w = metric_inv_sqrt(m);
  double worst = 0.0;
  for (const std::int64_t j : {static_cast<std::int64_t>(e), static_cast<std::int64_t>(other)}) {
    if (j < 0) continue;
    const SymEigen s = sym_eigen(w * pack_.metrics[static_cast<std::size_t>(j)] * w);
    worst = std::max({worst, std::abs(1.0 / std::sqrt(s.l_min) - 1.0), std::abs(1.0 / std::sqrt(s.l_max) - 1.0)});
  }
  const double f = std::clamp(1.0 - worst / o_.uniform_tolerance, 0.0, 1.0);
  return o_.c_b + f * (o_.c_uniform - o_.c_b);
}

// A fixed point's metric, scale, segment and vertex, checked (f: its index, for the message).
void Biter::check_fixed(const FixedPoint& fp, std::size_t f) const {
  const InputLocation where{{}, 0, "fixed point " + std::to_string(f)};
  validate_metric(fp.m, where);
  if (!(fp.scale > 0.0) || !std::isfinite(fp.scale)) throw InvalidInput("the scale must be positive", where);
  if (fp.segment >= static_cast<std::int32_t>(domain_.segments.size()))
    throw InvalidInput("segment " + std::to_string(fp.segment) + " does not exist", where);
  if (fp.vertex >= static_cast<std::int32_t>(domain_.vertices.size()))
    throw InvalidInput("vertex " + std::to_string(fp.vertex) + " does not exist", where);
}

// BiteConstraints::boundary_given: the fixed points are the whole protection, vertices included.
void Biter::take_given_boundary(std::span<const FixedPoint> fixed) {
  vertex_point_.assign(domain_.vertices.size(), -1);
  for (std::size_t f = 0; f < fixed.size(); ++f) {
    const FixedPoint& fp = fixed[f];
    check_fixed(fp, f);
    const std::size_t i = add_point(fp.x, fp.m, fp.scale, PointKind::kFixed, fp.vertex >= 0 ? -1 : fp.segment);
    if (fp.vertex >= 0) vertex_point_[static_cast<std::size_t>(fp.vertex)] = static_cast<std::int32_t>(i);
  }
  pack_.stats.fixed = fixed.size();
  for (const auto& s : domain_.segments)
    for (const std::uint32_t v : s)
      if (vertex_point_[v] < 0)
        throw InvalidInput("the boundary is given, but vertex " + std::to_string(v) + " has no fixed point",
                           domain_.vertex_location(v));
}

void Biter::finish_chains() {
  const std::size_t ns = domain_.segments.size();
  std::vector<std::vector<std::pair<double, std::uint32_t>>> on(ns);
  for (std::size_t i = 0; i < pack_.points.size(); ++i) {
    if ((pack_.kind[i] != PointKind::kSegment && pack_.kind[i] != PointKind::kFixed) || pack_.entity[i] < 0) continue;
    const auto s = static_cast<std::size_t>(pack_.entity[i]);
    const Vec2 &p = domain_.vertices[domain_.segments[s][0]], &q = domain_.vertices[domain_.segments[s][1]];
    on[s].push_back({(pack_.points[i] - p).dot(q - p) / (q - p).squaredNorm(), static_cast<std::uint32_t>(i)});
  }
  pack_.chain_offsets.assign(1, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    std::sort(on[s].begin(), on[s].end());
    pack_.chain_points.push_back(static_cast<std::uint32_t>(vertex_point_[domain_.segments[s][0]]));
    for (const auto& [u, i] : on[s]) pack_.chain_points.push_back(i);
    pack_.chain_points.push_back(static_cast<std::uint32_t>(vertex_point_[domain_.segments[s][1]]));
    pack_.chain_offsets.push_back(static_cast<std::uint32_t>(pack_.chain_points.size()));
  }
}

void Biter::check_options() const {
  if (!(o_.c_b > 0.0 && o_.c_b <= 2.0)) throw InvalidInput("c_b must be in (0, 2]", {{}, 0, "biting options"});
  if (!(o_.boundary_length > 0.0 && std::isfinite(o_.boundary_length)))
    throw InvalidInput("the boundary length must be positive", {{}, 0, "biting options"});
  if (o_.max_points == 0) throw InvalidInput("the point limit must be positive", {{}, 0, "biting options"});
  if (!(o_.c_uniform > 0.0 && o_.c_uniform <= 2.0)) throw InvalidInput("c_uniform must be in (0, 2]", {{}, 0, "biting options"});
  if (!(o_.uniform_tolerance > 0.0)) throw InvalidInput("the uniform tolerance must be positive", {{}, 0, "biting options"});
}

Packing Biter::protect_only() {
  check_options();
  protect_boundary({});
  finish_chains();
  return std::move(pack_);
}

Packing Biter::run() {
  check_options();
  if (constraints_.boundary_given)
    take_given_boundary(constraints_.fixed);
  else
    protect_boundary(constraints_.fixed);
  // Insert the protection ellipses into the front, then push its vertices once.
  auto grow = [&](std::size_t n) {
    a_.resize(n);
    w_.resize(n);
    arc_begin_.resize(n, 0);
    arc_count_.resize(n, 0);
    version_.resize(n, 0);
  };
  grow(pack_.points.size());
  for (std::uint32_t i = 0; i < pack_.points.size(); ++i) {
    a_[i] = pack_.metrics[i] / (pack_.scale[i] * pack_.scale[i]);
    w_[i] = metric_inv_sqrt(a_[i]);
    insert(i);
  }
  pushing_ = true;
  for (std::uint32_t i = 0; i < pack_.points.size(); ++i) push_ends(i);
  // Step 5: interior biting.
  while (!queue_.empty()) {
    const Candidate c = queue_.pop();
    if (version_[c.e] != c.version) {
      ++pack_.stats.stale;
      continue;
    }
    Vec2 x = arc_point(c.e, c.t);
    PointKind kind = PointKind::kInterior;
    std::int32_t entity = -1;
    // A seam (the neighbour's) or a required segment (kept whole): no new points on it.
    if (c.other < 0 && (is_flagged(constraints_.frozen_segments, -1 - c.other) ||
                        domain_.segment_required(static_cast<std::size_t>(-1 - c.other)))) {
      ++pack_.stats.frozen;
      continue;
    }
    if (c.other < 0) {  // on a segment: put it exactly there
      entity = -1 - c.other;
      const auto& seg = domain_.segments[static_cast<std::size_t>(entity)];
      const Vec2 &p = domain_.vertices[seg[0]], &q = domain_.vertices[seg[1]];
      const double u = std::clamp((x - p).dot(q - p) / (q - p).squaredNorm(), 0.0, 1.0);
      x = p + u * (q - p);
      kind = PointKind::kSegment;
    }
    // The coverage query: the arcs say x is uncovered, but their ends come from rounded
    // intersections; the R-tree of ellipses has the last word, so the packing property holds
    // whatever the rounding did. It is the query insert() needs anyway: an ellipse that holds x
    // has a box that holds x, which is the centre of the new ellipse's box, so the ellipses whose
    // boxes meet the new one's include every one that could cover x. (It was a point query of its
    // own, 9 % of the biter's instructions: callgrind, 10^5 points on a constant metric.)
    const Metric m = metric_at(x);
    const double scale = interior_scale(m, c.e, c.other);
    const Metric a = m / (scale * scale);
    near_.clear();
    tree_.query_box(box_around(x, ellipse_half_extents(a)), near_);
    if (covered(x, near_)) {
      ++pack_.stats.covered;
      ++pack_.stats.tree_queries;  // insert() counts the query otherwise
      continue;
    }
    const auto n = static_cast<std::uint32_t>(add_point(x, m, scale, kind, entity));
    grow(n + 1);
    a_[n] = a;
    w_[n] = metric_inv_sqrt(a_[n]);
    insert(n, true);
    ++(kind == PointKind::kSegment ? pack_.stats.segment_points : pack_.stats.interior);
    if ((n & 4095u) == 0) {
      if (o_.progress) o_.progress(n);
      if (o_.stop && o_.stop->load(std::memory_order_relaxed)) throw Cancelled("biting stopped at its caller's request");
    }
  }
  finish_chains();
  return std::move(pack_);
}

}  // namespace

void Packing::remove_points(std::span<const std::uint32_t> index) {
  std::size_t k = 0;
  for (std::size_t v = 0; v < index.size(); ++v) {
    if (index[v] == kRemoved) continue;
    const std::size_t to = index[v];  // == k, and <= v
    points[to] = points[v];
    metrics[to] = metrics[v];
    scale[to] = scale[v];
    kind[to] = kind[v];
    entity[to] = entity[v];
    k = to + 1;
  }
  points.resize(k);
  metrics.resize(k);
  scale.resize(k);
  kind.resize(k);
  entity.resize(k);
  std::size_t c = 0;
  for (std::size_t seg = 0; seg + 1 < chain_offsets.size(); ++seg) {
    const std::uint32_t begin = chain_offsets[seg], end = chain_offsets[seg + 1];
    chain_offsets[seg] = static_cast<std::uint32_t>(c);
    for (std::uint32_t i = begin; i < end; ++i)
      if (index[chain_points[i]] != kRemoved) chain_points[c++] = index[chain_points[i]];
  }
  if (!chain_offsets.empty()) chain_offsets.back() = static_cast<std::uint32_t>(c);
  chain_points.resize(c);
}

std::vector<std::array<std::uint32_t, 2>> Packing::constraints() const {
  std::vector<std::array<std::uint32_t, 2>> out;
  for (std::size_t s = 0; s + 1 < chain_offsets.size(); ++s)
    for (std::uint32_t i = chain_offsets[s]; i + 1 < chain_offsets[s + 1]; ++i)
      out.push_back({chain_points[i], chain_points[i + 1]});
  return out;
}

Packing protect_boundary(const Domain& domain, const MetricField& spacing, const BiteOptions& options,
                         std::span<const std::uint8_t> dense_segments) {
  Biter biter(domain, spacing, options, {}, dense_segments);
  return biter.protect_only();
}

Packing bite(const Domain& domain, const MetricField& spacing, const BiteOptions& options,
             const BiteConstraints& constraints) {
  Biter biter(domain, spacing, options, constraints);
  return biter.run();
}

}  // namespace bitemesh
