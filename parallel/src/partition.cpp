// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/parallel/partition.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh::parallel {
namespace {

Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }
double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// A piece of the estimated vertex count: one background triangle of the spacing.
struct Sample {
  Vec2 x;
  double w;  // estimated vertices in it
  Metric m;  // mean of its corner metrics
  // Its terms of coherence(): w * anisotropy, the doubled angle of the major axis as a unit
  // complex number, and w * (1 - anisotropy). Computed once (an eigen-decomposition, an atan2 and
  // a sincos each), not once for each candidate cut that it is on a side of.
  double w_aniso = 0;
  std::complex<double> doubled{1, 0};
  double w_iso = 0;
};

struct Cell {
  std::vector<std::uint32_t> segments, loose, samples;
  std::vector<Vec2> holes;
  int k = 1;  // leaves to make of it
  int depth = 0;
};

// A candidate cut: the line n . x = c, with direction d = perp(n) ... and what it would make.
struct Crossing {
  double t;  // position along d
  std::uint32_t segment;
  Vec2 x;
  std::int64_t snapped = -1;  // the segment's end that the seam starts from instead of x, or -1
};
struct Candidate {
  Vec2 n, d;
  double c = 0;
  std::vector<Crossing> crossings;         // sorted by t
  std::vector<std::uint8_t> piece_inside;  // piece between crossings i and i + 1 is a seam
  double cost = 0, weight_left = 0;
  bool nudged = false;
};

class Partitioner {
 public:
  Partitioner(const Domain& domain, const ControlSpacing& spacing, const PartitionOptions& o)
      : spacing_(spacing), o_(o), interior_(domain) {
    out_.domain = domain;
    out_.seam.assign(domain.segments.size(), 0);
    seg_cells_.assign(domain.segments.size(), {-1, -1});
    for (const Vec2& v : domain.vertices) vertex_metric_.push_back(spacing.at(v));
    degree_.assign(domain.vertices.size(), 0);
    for (const auto& sg : domain.segments) ++degree_[sg[0]], ++degree_[sg[1]];
    // Corners: where the boundary turns by more than corner_angle, or more or fewer than two
    // segments meet. A seam near one would crowd its protection.
    corner_.assign(domain.vertices.size(), 0);
    std::vector<std::array<std::int64_t, 2>> ends(domain.vertices.size(), {-1, -1});
    for (const auto& sg : domain.segments) {
      ends[sg[0]][ends[sg[0]][0] < 0 ? 0 : 1] = sg[1];
      ends[sg[1]][ends[sg[1]][0] < 0 ? 0 : 1] = sg[0];
    }
    for (std::size_t v = 0; v < domain.vertices.size(); ++v) {
      if (degree_[v] != 2) {
        corner_[v] = 1;
        continue;
      }
      const Vec2 a = domain.vertices[static_cast<std::size_t>(ends[v][0])] - domain.vertices[v];
      const Vec2 b = domain.vertices[static_cast<std::size_t>(ends[v][1])] - domain.vertices[v];
      // Straight through: a and b opposite. The turn is pi minus the angle between them.
      const double between = std::atan2(std::abs(cross(a, b)), a.dot(b));
      corner_[v] = M_PI - between > o.corner_angle;
    }
    // The density samples: background triangles with their centroid in the domain.
    const Mesh& bg = spacing.background().mesh();
    const std::vector<Metric>& bm = spacing.background().metrics();
    const double per_area = 2.0 / std::sqrt(3.0);
    for (const auto& t : bg.t2v) {
      const Vec2 &a = bg.vertices[t[0]], &b = bg.vertices[t[1]], &c = bg.vertices[t[2]];
      const Vec2 g = (a + b + c) / 3.0;
      if (interior_.classify(g) != 1) continue;
      const double area = 0.5 * std::abs(cross(b - a, c - a));
      double root = 0;
      for (const std::uint32_t v : t) root += std::sqrt(metric_det(bm[v]));
      Sample sm{g, area * root / 3.0 * per_area, (bm[t[0]] + bm[t[1]] + bm[t[2]]) / 3.0};
      const SymEigen e = sym_eigen(sm.m);
      const double aniso = 1.0 - std::sqrt(e.l_min / e.l_max);
      const Vec2 major = perp(e.v_max);
      sm.w_aniso = sm.w * aniso;
      sm.doubled = std::polar(1.0, 2.0 * std::atan2(major.y(), major.x()));
      sm.w_iso = sm.w * (1.0 - aniso);
      samples_.push_back(sm);
    }
  }

  Partition run() {
    const Domain& d = out_.domain;
    double total = 0;
    for (const Sample& s : samples_) total += s.w;
    int k = o_.parts > 0 ? o_.parts : static_cast<int>(std::max(1.0, std::ceil(total / o_.points_per_part)));
    k = std::min(k, 4096);
    Cell root;
    root.k = k;
    for (std::uint32_t s = 0; s < d.segments.size(); ++s) root.segments.push_back(s);
    std::vector<std::uint8_t> on_segment(d.vertices.size(), 0);
    for (const auto& s : d.segments) on_segment[s[0]] = on_segment[s[1]] = 1;
    for (std::uint32_t v = 0; v < d.vertices.size(); ++v)
      if (!on_segment[v] && interior_.classify(d.vertices[v]) == 1) root.loose.push_back(v);
    root.holes = d.holes;
    for (std::uint32_t i = 0; i < samples_.size(); ++i) root.samples.push_back(i);
    cells_.push_back(std::move(root));
    for (const std::uint32_t s : cells_[0].segments) seg_cells_[s] = {0, -1};
    split(0);
    for (const int id : leaves_) {
      const Cell& c = cells_[static_cast<std::size_t>(id)];
      Part p;
      p.segments = c.segments;
      p.loose = c.loose;
      p.holes = c.holes;
      for (const std::uint32_t i : c.samples) p.estimated_vertices += samples_[i].w;
      p.coherence = coherence(c.samples);
      out_.parts.push_back(std::move(p));
    }
    return std::move(out_);
  }

 private:
  // Splits cell `id` into its k leaves (depth first, lower side first), or makes it a leaf.
  void split(int id) {
    if (cells_[static_cast<std::size_t>(id)].k <= 1 || !try_split(id)) {
      leaves_.push_back(id);  // its segment list may still grow: a later cut can split its seams
      return;
    }
    const int left = child_[static_cast<std::size_t>(id)].first, right = child_[static_cast<std::size_t>(id)].second;
    split(left);
    split(right);
  }

  double coherence(const std::vector<std::uint32_t>& ids) const {
    std::complex<double> dir(0, 0);
    double w = 0, iso = 0;
    for (const std::uint32_t i : ids) {
      const Sample& s = samples_[i];
      dir += s.w_aniso * s.doubled;
      iso += s.w_iso;
      w += s.w;
    }
    return w > 0 ? (std::abs(dir) + iso) / w : 1.0;
  }

  // Metric length of the segment ab in the spacing (midpoint rule on 16 pieces).
  double metric_length_of(const Vec2& a, const Vec2& b) const {
    const int n = 16;
    double l = 0;
    std::uint32_t hint = MetricField::kNoHint;
    for (int i = 0; i < n; ++i) l += metric_length(spacing_.at_near(a + (i + 0.5) / n * (b - a), hint), (b - a) / n);
    return l;
  }

  // The cut n . x = c of cell `id`, if it is allowed: clear of every vertex, crossing segments
  // steeply enough, and cutting the domain.
  bool evaluate(const Cell& cell, Candidate& cand) const {
    const Domain& d = out_.domain;
    auto clear = [&](std::uint32_t v) {
      const Vec2& x = d.vertices[v];
      const Metric& m = vertex_metric_[v];
      const double gap = std::abs(cand.n.dot(x) - cand.c);
      // n^T M^{-1} n, by the adjugate: the squared Euclidean width of the unit ellipse along n.
      const Vec2& n = cand.n;
      const double width2 = (m(1, 1) * n.x() * n.x() - 2.0 * m(0, 1) * n.x() * n.y() + m(0, 0) * n.y() * n.y()) / metric_det(m);
      const double c = corner_[v] ? o_.corner_clearance : o_.vertex_clearance;
      return gap * gap >= c * c * width2;
    };
    for (const std::uint32_t v : cell.loose)
      if (!clear(v)) return false;
    const double min_sin = std::sin(o_.min_crossing_angle);
    cand.crossings.clear();
    // The ends of crossed segments are exempt from the clearance: a crossing closer to an end than
    // snap_length (metric) moves there, so that no boundary piece shorter than that appears; any
    // other vertex must be clear of the line.
    std::vector<std::uint8_t>& exempt = exempt_;
    exempt.assign(d.vertices.size(), 0);
    for (const std::uint32_t s : cell.segments) {
      const std::uint32_t a = d.segments[s][0], b = d.segments[s][1];
      const Vec2 &pa = d.vertices[a], &pb = d.vertices[b];
      const double da = cand.n.dot(pa) - cand.c, db = cand.n.dot(pb) - cand.c;
      if ((da < 0) == (db < 0)) continue;
      const Vec2 e = pb - pa;
      const double u = da / (da - db);
      const Vec2 x = pa + u * e;
      // Grazing, measured in the metric there: the angle that the seam's protection will see.
      const Metric root = metric_sqrt(spacing_.at(x));
      const Vec2 md = root * cand.d, me = root * e;
      if (std::abs(cross(md, me)) < min_sin * md.norm() * me.norm()) return false;
      Crossing cr{cand.d.dot(x), s, x, -1};
      if (u < 0.5 && metric_length(vertex_metric_[a], x - pa) < o_.snap_length) cr.snapped = a;
      if (u >= 0.5 && metric_length(vertex_metric_[b], pb - x) < o_.snap_length) cr.snapped = b;
      if (cr.snapped < 0 && d.segment_required(s)) return false;  // kept whole: cross it only at an end
      if (cr.snapped >= 0) {
        const auto v = static_cast<std::size_t>(cr.snapped);
        if (exempt[v] || degree_[v] != 2) return false;  // two crossings at one vertex, or a junction
        exempt[v] = 1;
        cr.x = d.vertices[v];
      }
      cand.crossings.push_back(cr);
    }
    for (const std::uint32_t s : cell.segments)
      for (const std::uint32_t v : d.segments[s])
        if (!exempt[v] && !clear(v)) return false;
    if (cand.crossings.size() < 2) return false;
    std::sort(cand.crossings.begin(), cand.crossings.end(), [](const Crossing& p, const Crossing& q) {
      return p.t != q.t ? p.t < q.t : p.segment < q.segment;
    });
    cand.piece_inside.assign(cand.crossings.size() - 1, 0);
    double length = 0;
    bool any = false;
    for (std::size_t i = 0; i + 1 < cand.crossings.size(); ++i) {
      const Vec2 &a = cand.crossings[i].x, &b = cand.crossings[i + 1].x;
      if (!((b - a).norm() > 0)) return false;
      const int where = interior_.classify(0.5 * (a + b));
      if (where < 0) return false;  // along a segment
      if (where == 0) continue;
      cand.piece_inside[i] = 1;
      any = true;
      length += metric_length_of(a, b);
    }
    if (!any) return false;
    std::vector<std::uint32_t> lo, hi;
    for (const std::uint32_t i : cell.samples) (cand.n.dot(samples_[i].x) < cand.c ? lo : hi).push_back(i);
    if (lo.empty() || hi.empty()) return false;
    cand.weight_left = 0;
    for (const std::uint32_t i : lo) cand.weight_left += samples_[i].w;
    cand.cost = length * (1.0 + (1.0 - coherence(lo)) + (1.0 - coherence(hi)));
    return true;
  }

  bool try_split(int id) {
    const Cell& cell = cells_[static_cast<std::size_t>(id)];
    double w = 0;
    Metric mean = Metric::Zero();
    for (const std::uint32_t i : cell.samples) {
      w += samples_[i].w;
      mean += samples_[i].w * samples_[i].m;
    }
    if (!(w > 0)) return false;
    const SymEigen e = sym_eigen(mean / w);
    const int k_left = cell.k / 2;
    const double f = static_cast<double>(k_left) / cell.k;
    Candidate best;
    bool found = false;
    // Cuts along the major and the minor axis first; if neither can be placed, six more directions
    // between them.
    std::vector<Vec2> normals{e.v_max, perp(e.v_max)};
    for (int j = 1; j < 4; ++j) {
      const double a = j * M_PI / 8.0;
      for (const Vec2& n0 : {e.v_max, perp(e.v_max)}) normals.push_back(Vec2(std::cos(a) * n0.x() - std::sin(a) * n0.y(), std::sin(a) * n0.x() + std::cos(a) * n0.y()));
    }
    for (std::size_t ni = 0; ni < normals.size(); ++ni) {
      if (ni == 2 && found) break;
      const Vec2 n = normals[ni];
      // The balancing position: the weighted quantile f of n . x, by a histogram.
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const std::uint32_t i : cell.samples) {
        const double p = n.dot(samples_[i].x);
        lo = std::min(lo, p);
        hi = std::max(hi, p);
      }
      if (!(hi > lo)) continue;
      constexpr int kBins = 4096;
      std::vector<double> bins(kBins, 0.0);
      for (const std::uint32_t i : cell.samples) {
        const int b = std::min(kBins - 1, static_cast<int>((n.dot(samples_[i].x) - lo) / (hi - lo) * kBins));
        bins[static_cast<std::size_t>(b)] += samples_[i].w;
      }
      double acc = 0, c0 = hi;
      for (int b = 0; b < kBins; ++b) {
        const double next = acc + bins[static_cast<std::size_t>(b)];
        if (next >= f * w) {
          const double frac = bins[static_cast<std::size_t>(b)] > 0 ? (f * w - acc) / bins[static_cast<std::size_t>(b)] : 0.5;
          c0 = lo + (b + frac) / kBins * (hi - lo);
          break;
        }
        acc = next;
      }
      // Nudge off vertices and grazing crossings: up to a quarter of the extent either way.
      Candidate cand;
      cand.n = n;
      cand.d = perp(n);
      for (int j = 0; j <= 100; ++j) {
        const double delta = (j % 2 ? 1 : -1) * ((j + 1) / 2) * 0.0025 * (hi - lo);
        cand.c = c0 + delta;
        if (!evaluate(cell, cand)) continue;
        cand.nudged = j > 0;
        if (!found || cand.cost < best.cost) {
          best = cand;
          found = true;
        }
        break;
      }
    }
    if (!found) return false;
    apply(id, best);
    return true;
  }

  std::uint32_t add_vertex(const Vec2& x, int marker) {
    Domain& d = out_.domain;
    d.vertices.push_back(x);
    d.vertex_markers.push_back(marker);
    if (!d.vertex_lines.empty()) d.vertex_lines.push_back(0);
    vertex_metric_.push_back(spacing_.at(x));
    degree_.push_back(0);
    corner_.push_back(1);  // a seam's junction
    return static_cast<std::uint32_t>(d.vertices.size() - 1);
  }

  std::uint32_t add_segment(std::uint32_t a, std::uint32_t b, int marker, std::size_t line, bool seam) {
    Domain& d = out_.domain;
    d.segments.push_back({a, b});
    ++degree_[a];
    ++degree_[b];
    d.segment_markers.push_back(marker);
    if (!d.segment_lines.empty()) d.segment_lines.push_back(line);
    // A split half stays on its curve (its parent's id, set by the caller); a seam is no curve.
    if (!d.segment_curves.empty()) d.segment_curves.push_back(Domain::kNoCurve);
    if (!d.required_segments.empty()) d.required_segments.push_back(0);  // a seam, or a split half (never of a required one)
    out_.seam.push_back(seam ? 1 : 0);
    seg_cells_.push_back({-1, -1});
    return static_cast<std::uint32_t>(d.segments.size() - 1);
  }

  void apply(int id, const Candidate& cut) {
    Domain& d = out_.domain;
    // Split the crossed segments at their crossing; the second halves join every cell that held
    // the segment (a seam is held by the cell on each side).
    std::vector<std::uint32_t> at(cut.crossings.size());
    std::vector<std::uint32_t> second_halves;
    for (std::size_t i = 0; i < cut.crossings.size(); ++i) {
      const std::uint32_t s = cut.crossings[i].segment;
      if (cut.crossings[i].snapped >= 0) {
        at[i] = static_cast<std::uint32_t>(cut.crossings[i].snapped);
        continue;
      }
      const int marker = s < d.segment_markers.size() ? d.segment_markers[s] : 0;
      at[i] = add_vertex(cut.crossings[i].x, out_.seam[s] ? 0 : marker);
      const std::uint32_t b = d.segments[s][1];
      d.segments[s][1] = at[i];
      --degree_[b];
      ++degree_[at[i]];
      const std::size_t line = s < d.segment_lines.size() ? d.segment_lines[s] : 0;
      const std::uint32_t t = add_segment(at[i], b, marker, line, out_.seam[s] != 0);
      if (!d.segment_curves.empty()) d.segment_curves[t] = d.segment_curves[s];
      seg_cells_[t] = seg_cells_[s];
      for (const int c : seg_cells_[t])
        if (c >= 0 && c != id) cells_[static_cast<std::size_t>(c)].segments.push_back(t);
      second_halves.push_back(t);
    }
    std::vector<std::uint32_t> seams;
    Vec2 first = cut.crossings.front().x, last = first;
    bool any = false;
    for (std::size_t i = 0; i + 1 < cut.crossings.size(); ++i) {
      if (!cut.piece_inside[i]) continue;
      seams.push_back(add_segment(at[i], at[i + 1], 0, 0, true));
      if (!any) first = cut.crossings[i].x;
      last = cut.crossings[i + 1].x;
      any = true;
    }
    out_.cuts.push_back({first, last, cells_[static_cast<std::size_t>(id)].depth});
    if (cut.nudged) ++out_.nudged;

    Cell lo, hi;
    {
      const Cell& c = cells_[static_cast<std::size_t>(id)];
      lo.k = c.k / 2;
      hi.k = c.k - lo.k;
      lo.depth = hi.depth = c.depth + 1;
      auto side_lo = [&](const Vec2& x) { return cut.n.dot(x) < cut.c; };
      std::vector<std::uint32_t> segs = c.segments;
      segs.insert(segs.end(), second_halves.begin(), second_halves.end());
      for (const std::uint32_t s : segs) {
        const Vec2 mid = 0.5 * (d.vertices[d.segments[s][0]] + d.vertices[d.segments[s][1]]);
        (side_lo(mid) ? lo : hi).segments.push_back(s);
      }
      for (const std::uint32_t v : c.loose) (side_lo(d.vertices[v]) ? lo : hi).loose.push_back(v);
      for (const Vec2& h : c.holes) (side_lo(h) ? lo : hi).holes.push_back(h);
      for (const std::uint32_t i : c.samples) (side_lo(samples_[i].x) ? lo : hi).samples.push_back(i);
    }
    lo.segments.insert(lo.segments.end(), seams.begin(), seams.end());
    hi.segments.insert(hi.segments.end(), seams.begin(), seams.end());
    const int lo_id = static_cast<int>(cells_.size()), hi_id = lo_id + 1;
    auto retag = [&](const Cell& c, int cid) {
      for (const std::uint32_t s : c.segments) {
        auto& owners = seg_cells_[s];
        if (owners[0] == id || owners[0] < 0) owners[0] = cid;
        else if (owners[1] == id || owners[1] < 0) owners[1] = cid;
      }
    };
    cells_[static_cast<std::size_t>(id)].segments.clear();
    cells_[static_cast<std::size_t>(id)].samples.clear();
    cells_.push_back(std::move(lo));
    cells_.push_back(std::move(hi));
    // Seams are new (no owner yet): the first retag takes slot 0, the second slot 1.
    retag(cells_[static_cast<std::size_t>(lo_id)], lo_id);
    retag(cells_[static_cast<std::size_t>(hi_id)], hi_id);
    child_.resize(cells_.size(), {-1, -1});
    child_[static_cast<std::size_t>(id)] = {lo_id, hi_id};
  }

  const ControlSpacing& spacing_;
  PartitionOptions o_;
  DomainInterior interior_;
  Partition out_;
  std::vector<Sample> samples_;
  std::vector<Metric> vertex_metric_;
  std::vector<Cell> cells_;
  std::vector<std::array<int, 2>> seg_cells_;  // the (at most two) cells holding each segment
  std::vector<std::pair<int, int>> child_;
  std::vector<int> leaves_;  // leaf cells, depth first
  mutable std::vector<std::uint8_t> exempt_;  // evaluate()'s scratch
  std::vector<std::uint32_t> degree_;  // segments at each vertex
  std::vector<std::uint8_t> corner_;   // see the constructor
};

}  // namespace

Partition partition(const Domain& domain, const ControlSpacing& spacing, const PartitionOptions& o) {
  if (!(o.points_per_part >= 1.0)) throw InvalidInput("points per part must be >= 1", {{}, 0, "partition options"});
  if (o.parts < 0 || o.parts > 4096) throw InvalidInput("the part count must be in [0, 4096]", {{}, 0, "partition options"});
  if (!(o.vertex_clearance >= 0.0)) throw InvalidInput("the vertex clearance must be >= 0", {{}, 0, "partition options"});
  if (!(o.min_crossing_angle >= 0.0 && o.min_crossing_angle < 1.5)) throw InvalidInput("the crossing angle must be in [0, 1.5)", {{}, 0, "partition options"});
  Partitioner p(domain, spacing, o);
  return p.run();
}

Domain part_domain(const Partition& partition, std::size_t k, std::vector<std::uint32_t>& vertex_map,
                   std::vector<std::uint32_t>& segment_map) {
  const Domain& d = partition.domain;
  const Part& part = partition.parts.at(k);
  Domain out;
  out.source = d.source + " (part " + std::to_string(k) + ")";
  vertex_map.clear();
  segment_map.clear();
  std::vector<std::uint32_t> local(d.vertices.size(), 0xffffffffu);
  auto use = [&](std::uint32_t v) {
    if (local[v] == 0xffffffffu) {
      local[v] = static_cast<std::uint32_t>(out.vertices.size());
      out.vertices.push_back(d.vertices[v]);
      out.vertex_markers.push_back(v < d.vertex_markers.size() ? d.vertex_markers[v] : 0);
      vertex_map.push_back(v);
    }
    return local[v];
  };
  for (const std::uint32_t s : part.segments) {
    out.segments.push_back({use(d.segments[s][0]), use(d.segments[s][1])});
    out.segment_markers.push_back(s < d.segment_markers.size() ? d.segment_markers[s] : 0);
    if (s < d.segment_curves.size()) out.segment_curves.push_back(d.segment_curves[s]);
    if (!d.required_segments.empty()) out.required_segments.push_back(d.segment_required(s) ? 1 : 0);
    segment_map.push_back(s);
  }
  for (const std::uint32_t v : part.loose) use(v);
  for (const Vec2& h : part.holes)
    if (enclosed_by_segments(out, h)) out.holes.push_back(h);
  return out;
}

}  // namespace bitemesh::parallel
