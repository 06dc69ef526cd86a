// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/io/medit_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/algebra/predicates.hpp"
#include "io/huge_pages.hpp"
#include "io/sol_select.hpp"
#include "io/text_tokens.hpp"
#include "io/text_writer.hpp"

namespace bitemesh {
namespace {

using detail::lower;
using detail::Real;
using detail::Tokens;

using detail::What;

using detail::vertex_index;

void read_header(Tokens& t, const std::string& kw, int& dim) {
  if (kw == "meshversionformatted") {
    const long long v = t.integer("mesh version");
    if (v < 1 || v > 4) t.fail("unsupported MeshVersionFormatted " + std::to_string(v));
  } else if (kw == "dimension") {
    const long long d = t.integer("dimension");
    if (d != 2 && d != 3) t.fail("dimension must be 2 (or 3 with z = 0), not " + std::to_string(d));
    dim = static_cast<int>(d);
  }
}

// The next section's keyword (lower case) and its line, past the header keywords (which set dim);
// false at End or at the end of the file.
bool next_section(Tokens& t, int& dim, std::string& kw, std::size_t& kw_line) {
  while (!t.done()) {
    kw_line = t.line();
    kw = lower(std::string(t.word("a keyword")));
    if (kw == "end") return false;
    if (kw != "meshversionformatted" && kw != "dimension") return true;
    read_header(t, kw, dim);
  }
  return false;
}

// The sections bitemesh reads past, by the layout of their entries: 'i' an integer, 'r' a real,
// 'd' Dimension reals. Those of mmg (Ridges: edge numbers; Normals, Tangents and their
// vertex maps) and of BAMG (FreeFem's savemesh and ffbamg: the geometry and support maps).
using Layout = std::string_view;
const Layout* layout_of(const std::string& kw) {
  static const std::map<std::string, Layout, std::less<>> layouts = {
      {"quadrilaterals", "iiiii"},
      {"tetrahedra", "iiiii"},
      {"ridges", "i"},
      {"requiredtriangles", "i"},
      {"normals", "d"},
      {"tangents", "d"},
      {"normalatvertices", "ii"},
      {"tangentatvertices", "ii"},
      {"subdomainfrommesh", "iiii"},
      {"subdomainfromgeom", "iiii"},
      {"vertexongeometricvertex", "ii"},
      {"vertexongeometricedge", "iir"},
      {"edgeongeometricedge", "ii"},
      {"vertexonsupportvertex", "ii"},
      {"vertexonsupportedge", "iir"},
      {"vertexonsupporttriangle", "iirr"},
  };
  const auto it = layouts.find(kw);
  return it == layouts.end() ? nullptr : &it->second;
}

bool is_string_keyword(const std::string& kw) {
  return kw == "identifier" || kw == "geometry" || kw == "meshsupportofvertices" || kw == "identityofmeshsupport";
}

void skip_entries(Tokens& t, const std::string& kw, long long n, Layout layout, int dim) {
  const std::string label = kw + " entry";
  for (long long k = 0; k < n; ++k)
    for (const char c : layout) {
      if (c == 'i') {
        t.integer(detail::What{label.c_str(), k + 1});
      } else {
        for (int j = 0; j < (c == 'd' ? dim : 1); ++j) t.real(detail::What{label.c_str(), k + 1});
      }
    }
}

}  // namespace

Mesh parse_medit_mesh(std::istream& in, const std::string& name) {
  Tokens t(in, name);
  Mesh m;
  m.source = name;
  int dim = 0;
  long long nv = -1;
  std::string kw;
  std::size_t kw_line = 0;
  while (next_section(t, dim, kw, kw_line)) {
    if (dim == 0) throw InvalidInput(detail::quoted(kw) + " before Dimension", {name, kw_line, ""});
    if (is_string_keyword(kw)) {  // BAMG's provenance strings: no count, one quoted string
      const std::string_view v = t.word(kw + " string");
      if (v.size() < 2 || v.front() != '"' || v.back() != '"')
        throw InvalidInput(kw + " must be followed by a quoted string, not " + detail::quoted(v), {name, t.last_line(), ""});
      continue;
    }
    if (kw != "vertices" && nv < 0)
      throw InvalidInput("section " + detail::quoted(kw) + " before Vertices", {name, kw_line, ""});
    const long long n = t.count(kw + " count");
    if (kw == "vertices") {
      nv = n;
      detail::reserve_huge(m.vertices, t.reservation(n, 6));  // "x y r\n": 6 bytes at least
      detail::reserve_huge(m.vertex_refs, t.reservation(n, 6));
      for (long long k = 0; k < n; ++k) {
        const double x = t.real(What{"vertex", k + 1, "x"}), y = t.real(What{"vertex", k + 1, "y"});
        if (dim == 3 && t.real(What{"vertex", k + 1, "z"}) != 0.0)
          t.fail("vertex " + std::to_string(k + 1) + " has z != 0: not a planar mesh");
        m.vertices.emplace_back(x, y);
        m.vertex_refs.push_back(static_cast<int>(t.integer(What{"vertex", k + 1, "reference"})));
      }
    } else if (kw == "edges") {
      detail::reserve_huge(m.e2v, m.e2v.size() + t.reservation(n, 6));
      detail::reserve_huge(m.edge_refs, m.edge_refs.size() + t.reservation(n, 6));
      for (long long k = 0; k < n; ++k) {
        const std::uint32_t a = vertex_index(t, nv, What{"edge", k + 1, "vertex"});
        const std::uint32_t b = vertex_index(t, nv, What{"edge", k + 1, "vertex"});
        m.e2v.push_back({a, b});
        m.edge_refs.push_back(static_cast<int>(t.integer(What{"edge", k + 1, "reference"})));
      }
    } else if (kw == "triangles") {
      detail::reserve_huge(m.t2v, m.t2v.size() + t.reservation(n, 8));
      detail::reserve_huge(m.triangle_refs, m.triangle_refs.size() + t.reservation(n, 8));
      for (long long k = 0; k < n; ++k) {
        std::array<std::uint32_t, 3> tri{};
        for (auto& v : tri) v = vertex_index(t, nv, What{"triangle", k + 1, "vertex"});
        m.t2v.push_back(tri);
        m.triangle_refs.push_back(static_cast<int>(t.integer(What{"triangle", k + 1, "reference"})));
      }
    } else if (kw == "requirededges") {
      for (long long k = 0; k < n; ++k) {
        const long long e = t.integer(What{"requirededges entry", k + 1});
        if (e < 1 || e > static_cast<long long>(m.e2v.size()))
          throw InvalidInput("RequiredEdges entry " + std::to_string(k + 1) + ": " + std::to_string(e) +
                                 " is not an edge (the mesh has " + std::to_string(m.e2v.size()) + " edges before it, numbered from 1)",
                             {name, t.last_line(), ""});
        m.required_edges.push_back(static_cast<std::uint32_t>(e - 1));
      }
    } else if (kw == "corners" || kw == "requiredvertices") {
      for (long long k = 0; k < n; ++k) {
        const std::uint32_t v = vertex_index(t, nv, kw + " entry");
        (kw == "corners" ? m.corners : m.required_vertices).push_back(v);
      }
    } else if (const Layout* layout = layout_of(kw)) {
      skip_entries(t, kw, n, *layout, dim);
    } else {
      throw InvalidInput("unknown or unsupported keyword " + detail::quoted(kw) +
                             " (its layout is unknown, so it cannot be skipped)",
                         {name, kw_line, ""});
    }
  }
  if (nv < 0) throw InvalidInput("no Vertices section", {name, 0, ""});
  return m;
}

Mesh read_medit_mesh(const std::string& path) {
  if (path.ends_with(".meshb")) return read_meshb(path);
  std::ifstream f(path);
  if (!f) throw InvalidInput("cannot open the file for reading", {path, 0, ""});
  return parse_medit_mesh(f, path);
}

SolValues parse_medit_sol_values(std::istream& in, const std::string& name, std::size_t expected_vertices,
                                 const SolSelect& select) {
  Tokens t(in, name);
  int dim = 0;
  SolValues out;
  bool have = false;
  std::string kw;
  std::size_t kw_line = 0;
  while (next_section(t, dim, kw, kw_line)) {
    if (kw != "solatvertices") throw InvalidInput("unknown or unsupported keyword " + detail::quoted(kw), {name, kw_line, ""});
    if (have) throw InvalidInput("a second SolAtVertices section", {name, kw_line, ""});
    if (dim != 2) throw InvalidInput("SolAtVertices needs 'Dimension 2' before it", {name, kw_line, ""});
    const std::size_t count_line = t.line();
    const long long n = t.count("SolAtVertices count");
    if (static_cast<std::size_t>(n) != expected_vertices)
      throw InvalidInput("has " + std::to_string(n) + " values but the mesh has " + std::to_string(expected_vertices) +
                             " vertices",
                         {name, count_line, ""});
    const std::size_t types_line = t.line();
    const long long ntypes = t.count("number of solutions");
    if (ntypes < 1 || ntypes > 64) t.fail("the number of solutions must be 1 to 64, not " + std::to_string(ntypes));
    std::vector<int> types;
    std::size_t width = 0;  // values per vertex, all solutions
    for (long long k = 0; k < ntypes; ++k) {
      const long long type = t.integer("solution type");
      if (detail::sol_width(type) == 0)
        throw InvalidInput("unknown solution type " + std::to_string(type) + " (1 to 4 are)", {name, t.last_line(), ""});
      types.push_back(static_cast<int>(type));
      width += detail::sol_width(type);
    }
    std::string why;
    const std::size_t pick = detail::pick_solution(types, select, why);
    if (!why.empty()) throw InvalidInput(why, {name, types_line, ""});
    const detail::SolPick layout = detail::pick_layout(types, pick, select, out);
    const std::size_t first = layout.first, per = layout.per;  // the values read within a vertex's line
    detail::reserve_huge(out.values, t.reservation(n * static_cast<long long>(per), 2 * width / per));
    static const char* const kOfVertex[] = {"value 1 of vertex", "value 2 of vertex", "value 3 of vertex", "value 4 of vertex"};
    out.vertices = static_cast<std::size_t>(n);
    for (long long k = 0; k < n; ++k) {
      // Lines are kept per vertex only once a vertex does not start the line after the last one's.
      const std::size_t line = t.line();
      if (k == 0) {
        out.first_line = line;
      } else if (!out.lines.empty()) {
        out.lines.push_back(line);
      } else if (line != out.first_line + static_cast<std::size_t>(k)) {
        detail::reserve_huge(out.lines, t.reservation(n, 2 * width));
        for (long long j = 0; j < k; ++j) out.lines.push_back(out.first_line + static_cast<std::size_t>(j));
        out.lines.push_back(line);
      }
      if (width == per && per <= 4) {  // the common case: one solution
        for (std::size_t c = 0; c < per; ++c) out.values.push_back(t.real(What{kOfVertex[c], k + 1}));
        continue;
      }
      for (std::size_t c = 0; c < width; ++c) {
        const double x = t.real(What{"a value of vertex", k + 1});
        if (c >= first && c < first + per) out.values.push_back(x);
      }
    }
    have = true;
  }
  if (!have) throw InvalidInput("no SolAtVertices section", {name, 0, ""});
  return out;
}

SolValues read_medit_sol_values(const std::string& path, std::size_t expected_vertices, const SolSelect& select) {
  if (path.ends_with(".solb")) return read_solb_values(path, expected_vertices, select);
  std::ifstream f(path);
  if (!f) throw InvalidInput("cannot open the file for reading", {path, 0, ""});
  return parse_medit_sol_values(f, path, expected_vertices, select);
}

namespace {

// The metrics of a .sol's values: a size h becomes I / h^2. \throws InvalidMetric naming the vertex.
std::vector<Metric> metrics_of(const SolValues& sol, const std::string& name) {
  std::vector<Metric> out;
  detail::reserve_huge(out, sol.vertices);
  // The location (a copy of the file name and a string per vertex) is built on the error path
  // only: at 10^7 vertices building it for every vertex cost more than parsing the numbers.
  auto where = [&](std::size_t k) { return InputLocation{name, sol.line(k), "vertex " + std::to_string(k + 1)}; };
  for (std::size_t k = 0; k < sol.vertices; ++k) {
    if (sol.type == 1) {
      const double h = sol.values[k];
      if (!(h > 0.0)) throw InvalidMetric("size " + detail::format_real(h) + " is not positive", where(k));
      // Validated with the file's location: 1 / h^2 of a tiny or huge h is out of range.
      const double d = 1.0 / (h * h);
      out.emplace_back().setZero();
      out.back()(0, 0) = out.back()(1, 1) = d;
    } else {
      const double* v = &sol.values[3 * k];
      out.emplace_back() << v[0], v[1], v[1], v[2];
    }
    if (!is_valid_metric(out.back())) validate_metric(out.back(), where(k));
  }
  return out;
}

}  // namespace

std::vector<Metric> parse_medit_sol(std::istream& in, const std::string& name, std::size_t expected_vertices, int index) {
  return metrics_of(parse_medit_sol_values(in, name, expected_vertices, {SolSelect::Want::kMetric, index}), name);
}

std::vector<Metric> read_medit_sol(const std::string& path, std::size_t expected_vertices, int index) {
  if (path.ends_with(".solb")) return metrics_of(read_solb_values(path, expected_vertices, {SolSelect::Want::kMetric, index}), path);
  std::ifstream f(path);
  if (!f) throw InvalidInput("cannot open the file for reading", {path, 0, ""});
  return parse_medit_sol(f, path, expected_vertices, index);
}

namespace {

void check_version(int version, const std::string& path) {
  if (version != 1 && version != 2)
    throw InvalidInput("MeshVersionFormatted " + std::to_string(version) + " cannot be written as text (1 or 2 can)", {path, 0, ""});
}

}  // namespace

void write_medit_mesh(const Mesh& m, const std::string& path, bool overwrite, int version) {
  check_version(version, path);
  const bool single = version == 1;
  write_file_atomically(path, [&](std::ostream& os) {
    detail::TextWriter f(os);
    f << "MeshVersionFormatted " << version << "\nDimension 2\n\nVertices\n" << m.vertices.size() << '\n';
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      f << Real{m.vertices[v].x(), single} << ' ' << Real{m.vertices[v].y(), single} << ' ' << (v < m.vertex_refs.size() ? m.vertex_refs[v] : 0)
        << '\n';
    if (!m.e2v.empty()) {
      f << "\nEdges\n" << m.e2v.size() << '\n';
      for (std::size_t e = 0; e < m.e2v.size(); ++e)
        f << m.e2v[e][0] + 1 << ' ' << m.e2v[e][1] + 1 << ' ' << (e < m.edge_refs.size() ? m.edge_refs[e] : 0) << '\n';
    }
    f << "\nTriangles\n" << m.t2v.size() << '\n';
    for (std::size_t t = 0; t < m.t2v.size(); ++t)
      f << m.t2v[t][0] + 1 << ' ' << m.t2v[t][1] + 1 << ' ' << m.t2v[t][2] + 1 << ' '
        << (t < m.triangle_refs.size() ? m.triangle_refs[t] : 0) << '\n';
    for (const auto& [name, list] : {std::pair{"Corners", &m.corners}, std::pair{"RequiredVertices", &m.required_vertices},
                                     std::pair{"RequiredEdges", &m.required_edges}}) {
      if (list->empty()) continue;
      f << '\n' << name << '\n' << list->size() << '\n';
      for (std::uint32_t v : *list) f << v + 1 << '\n';
    }
    f << "\nEnd\n";
    f.flush();
  }, overwrite);
}

void write_medit_sol(std::span<const Metric> metrics, const std::string& path, bool overwrite, int version) {
  check_version(version, path);
  const bool single = version == 1;
  write_file_atomically(path, [&](std::ostream& os) {
    detail::TextWriter f(os);
    f << "MeshVersionFormatted " << version << "\nDimension 2\n\nSolAtVertices\n" << metrics.size() << "\n1 3\n";
    for (const Metric& m : metrics) f << Real{m(0, 0), single} << ' ' << Real{m(0, 1), single} << ' ' << Real{m(1, 1), single} << '\n';
    f << "\nEnd\n";
    f.flush();
  }, overwrite);
}

std::size_t SolValues::width() const {
  if (types.empty()) return detail::sol_width(type);
  std::size_t w = 0;
  for (const int t : types) w += detail::sol_width(t);
  return w;
}

namespace detail {

void check_sol_values(const SolValues& sol, const std::string& path) {
  const std::vector<int> one{sol.type};
  for (const int t : sol.types.empty() ? one : sol.types)
    if (sol_width(t) == 0) throw InvalidInput("unknown solution type " + std::to_string(t) + " (1 to 4 are)", {path, 0, ""});
  if (sol.types.size() > 64) throw InvalidInput("more than 64 solutions", {path, 0, ""});
  if (sol.values.size() != sol.vertices * sol.width())
    throw InvalidInput(std::to_string(sol.values.size()) + " values for " + std::to_string(sol.vertices) + " vertices of " +
                           std::to_string(sol.width()) + " each",
                       {path, 0, ""});
}

}  // namespace detail

void write_medit_sol_values(const SolValues& sol, const std::string& path, bool overwrite, int version) {
  if (path.ends_with(".solb")) return write_solb_values(sol, path, version, overwrite);
  check_version(version, path);
  detail::check_sol_values(sol, path);
  const bool single = version == 1;
  const std::vector<int> types = sol.types.empty() ? std::vector<int>{sol.type} : sol.types;
  const std::size_t width = sol.width();
  write_file_atomically(path, [&](std::ostream& os) {
    detail::TextWriter f(os);
    f << "MeshVersionFormatted " << version << "\nDimension 2\n\nSolAtVertices\n" << sol.vertices << '\n' << types.size();
    for (const int t : types) f << ' ' << t;
    f << '\n';
    for (std::size_t k = 0; k < sol.vertices; ++k) {
      for (std::size_t c = 0; c < width; ++c) {
        if (c) f << ' ';
        f << Real{sol.values[k * width + c], single};
      }
      f << '\n';
    }
    f << "\nEnd\n";
    f.flush();
  }, overwrite);
}

namespace {

// The distance from `from` along the unit direction `dir` to the first segment of `d` that the ray
// crosses (infinity if none); segments through `from` itself are skipped.
double ray_depth(const Domain& d, const Vec2& from, const Vec2& dir) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : d.segments) {
    const Vec2 a = d.vertices[s[0]], b = d.vertices[s[1]], e = b - a;
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (den == 0.0) continue;
    const Vec2 w = a - from;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;   // along the ray
    const double u = (w.x() * dir.y() - w.y() * dir.x()) / den;  // along the segment
    if (t > 1e-12 * (1.0 + e.norm()) && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

// The distance from p to the nearest segment of d.
double distance_to_segments(const Domain& d, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : d.segments) {
    const Vec2 a = d.vertices[s[0]], e = d.vertices[s[1]] - a;
    const double len2 = e.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * e - p).norm());
  }
  return best;
}

}  // namespace

Domain domain_from_mesh_boundary(const Mesh& mesh) {
  if (mesh.e2v.empty() && mesh.t2v.empty())
    throw InvalidInput("the mesh has neither Edges nor Triangles, so it bounds no domain", {mesh.source, 0, ""});
  // The triangles' edges in (smaller vertex, larger vertex) order: how many triangles share each,
  // the first one's orientation (its triangle on the left) and the first two triangles. Those of
  // one triangle are the boundary. A counting sort of the half-edges on their smaller vertex, then
  // each vertex's few half-edges matched by their other end (a std::map of the edges took 1.9 s of
  // a 10^6-vertex background's 2.3 s here).
  struct EdgeUse {
    std::uint32_t lo = 0, hi = 0;
    int count = 0;
    bool segment = false;  // one of the domain's segments (below)
    std::array<std::uint32_t, 2> oriented{};
    std::array<std::uint32_t, 2> triangles{};
  };
  std::vector<EdgeUse> edge_use;
  {
    const std::size_t nt = mesh.t2v.size();
    std::vector<std::uint8_t> ccw(nt);
    for (std::size_t ti = 0; ti < nt; ++ti) {
      const auto& t = mesh.t2v[ti];
      ccw[ti] = orient2d(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]) >= 0;
    }
    auto ends = [&](std::size_t h) {
      const auto& t = mesh.t2v[h / 3];
      return std::array<std::uint32_t, 2>{t[h % 3], t[(h % 3 + 1) % 3]};
    };
    auto lo_of = [&](std::size_t h) { const auto e = ends(h); return std::min(e[0], e[1]); };
    auto hi_of = [&](std::size_t h) { const auto e = ends(h); return std::max(e[0], e[1]); };
    std::vector<std::uint32_t> first(mesh.vertices.size() + 1, 0);
    for (std::size_t h = 0; h < 3 * nt; ++h) ++first[lo_of(h) + 1];
    for (std::size_t v = 1; v < first.size(); ++v) first[v] += first[v - 1];
    std::vector<std::uint32_t> half, cursor(first.begin(), first.end() - 1);
    detail::reserve_huge(half, 3 * nt);
    half.resize(3 * nt);
    for (std::size_t h = 0; h < 3 * nt; ++h) half[cursor[lo_of(h)]++] = static_cast<std::uint32_t>(h);
    detail::reserve_huge(edge_use, 3 * nt / 2 + mesh.vertices.size());
    for (std::size_t v = 0; v + 1 < first.size(); ++v) {
      const auto b = half.begin() + first[v], e = half.begin() + first[v + 1];
      // Insertion sort by the other end: stable (triangle order within an edge), a few items.
      for (auto i = b; i != e; ++i)
        for (auto j = i; j != b && hi_of(*(j - 1)) > hi_of(*j); --j) std::iter_swap(j - 1, j);
      for (auto i = b; i != e; ++i) {
        const std::uint32_t h = *i, ti = h / 3;
        if (edge_use.empty() || edge_use.back().lo != v || edge_use.back().hi != hi_of(h)) {
          EdgeUse u;
          u.lo = static_cast<std::uint32_t>(v), u.hi = hi_of(h);
          const auto [a, c] = ends(h);
          u.oriented = ccw[ti] ? std::array<std::uint32_t, 2>{a, c} : std::array<std::uint32_t, 2>{c, a};
          edge_use.push_back(u);
        }
        EdgeUse& u = edge_use.back();
        if (u.count < 2) u.triangles[static_cast<std::size_t>(u.count)] = ti;
        ++u.count;
      }
    }
  }
  auto edge_of = [&](std::uint32_t a, std::uint32_t b) -> EdgeUse* {
    const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
    const auto it = std::lower_bound(edge_use.begin(), edge_use.end(), std::pair{lo, hi},
                                     [](const EdgeUse& u, const std::pair<std::uint32_t, std::uint32_t>& k) {
                                       return u.lo != k.first ? u.lo < k.first : u.hi < k.second;
                                     });
    return it != edge_use.end() && it->lo == lo && it->hi == hi ? &*it : nullptr;
  };
  std::vector<std::array<std::uint32_t, 2>> tri_boundary;
  for (const EdgeUse& u : edge_use)
    if (u.count == 1) tri_boundary.push_back(u.oriented);
  auto ref_of = [&](std::uint32_t t) { return t < mesh.triangle_refs.size() ? mesh.triangle_refs[t] : 0; };
  Domain d;
  d.source = mesh.source;
  std::vector<std::int64_t> renumber(mesh.vertices.size(), -1);
  auto use = [&](std::uint32_t v) {
    if (renumber[v] < 0) {
      renumber[v] = static_cast<std::int64_t>(d.vertices.size());
      d.vertices.push_back(mesh.vertices[v]);
      d.vertex_markers.push_back(mesh.vertex_refs.size() > v ? mesh.vertex_refs[v] : 0);
    }
    return static_cast<std::uint32_t>(renumber[v]);
  };
  const bool from_edges = !mesh.e2v.empty();
  const auto& edges = from_edges ? mesh.e2v : tri_boundary;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    d.segments.push_back({use(edges[e][0]), use(edges[e][1])});
    d.segment_markers.push_back(from_edges && e < mesh.edge_refs.size() ? mesh.edge_refs[e] : 0);
  }
  // Subdomains (issue 24): an edge between two triangles of different references is an internal
  // boundary, constrained and protected like any other (reference 0 unless Edges gives one), and
  // each connected subdomain gets a region point with its reference, which the mesh's triangles
  // take (pipeline.hpp, finish()), as mmg2d keeps them.
  for (const auto& e : edges)
    if (EdgeUse* u = edge_of(e[0], e[1])) u->segment = true;
  for (EdgeUse& u : edge_use)
    if (u.count == 2 && ref_of(u.triangles[0]) != ref_of(u.triangles[1]) && !u.segment) {
      u.segment = true;
      d.segments.push_back({use(u.lo), use(u.hi)});
      d.segment_markers.push_back(0);
    }
  if (!mesh.t2v.empty()) {
    std::vector<std::uint32_t> component(mesh.t2v.size());
    std::iota(component.begin(), component.end(), 0u);
    auto root = [&](std::uint32_t t) {
      while (component[t] != t) t = component[t] = component[component[t]];
      return t;
    };
    for (const EdgeUse& u : edge_use)
      if (u.count == 2 && !u.segment) component[root(u.triangles[0])] = root(u.triangles[1]);
    // Each subdomain's point: the incentre of its triangle with the largest inscribed circle, the
    // point furthest from the subdomain's boundary that a triangle offers (curve resampling moves
    // the boundary by up to its tolerance).
    std::map<std::uint32_t, std::pair<double, std::uint32_t>> best;  // root -> (inradius, triangle)
    for (std::uint32_t ti = 0; ti < mesh.t2v.size(); ++ti) {
      const auto& t = mesh.t2v[ti];
      const Vec2 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
      const double perimeter = (b - a).norm() + (c - b).norm() + (a - c).norm();
      const double area = 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
      const double inradius = perimeter > 0.0 ? 2.0 * area / perimeter : 0.0;
      auto [it, fresh] = best.try_emplace(root(ti), inradius, ti);
      if (!fresh && inradius > it->second.first) it->second = {inradius, ti};
    }
    for (const auto& [r, b] : best) {
      if (!(b.first > 0.0)) continue;  // only degenerate triangles: no point inside
      const auto& t = mesh.t2v[b.second];
      const Vec2 &p = mesh.vertices[t[0]], &q = mesh.vertices[t[1]], &w = mesh.vertices[t[2]];
      const double la = (w - q).norm(), lb = (p - w).norm(), lc = (q - p).norm();
      d.regions.push_back({(la * p + lb * q + lc * w) / (la + lb + lc), ref_of(b.second), -1.0});
    }
  }
  // Corners and required vertices are kept, on the boundary or not (a required vertex inside is a
  // loose vertex of the domain, which biting protects like any input vertex), as mmg2d keeps them.
  for (const auto* list : {&mesh.corners, &mesh.required_vertices})
    for (std::uint32_t v : *list) d.required_vertices.push_back(use(v));
  // Required edges: segments kept whole (segment e is mesh edge e: Edges come first), their ends
  // required vertices.
  for (const std::uint32_t e : mesh.required_edges) {
    if (e >= mesh.e2v.size()) continue;
    d.required_segments.resize(d.segments.size(), 0);
    d.required_segments[e] = 1;
    for (const std::uint32_t v : mesh.e2v[e])
      if (renumber[v] >= 0) d.required_vertices.push_back(static_cast<std::uint32_t>(renumber[v]));
  }
  std::sort(d.required_vertices.begin(), d.required_vertices.end());
  d.required_vertices.erase(std::unique(d.required_vertices.begin(), d.required_vertices.end()), d.required_vertices.end());
  // Hole seeds: just right of a triangle boundary edge lies outside the mesh; if that point is
  // still enclosed by the segments, it is in a hole. One seed per hole loop.
  std::vector<std::uint32_t> loop_of(d.vertices.size());
  std::iota(loop_of.begin(), loop_of.end(), 0u);
  auto find = [&](std::uint32_t v) {
    while (loop_of[v] != v) v = loop_of[v] = loop_of[loop_of[v]];
    return v;
  };
  // (Edges may list only part of the triangles' boundary: skip the edges that are not segments.)
  auto in_domain = [&](const std::array<std::uint32_t, 2>& e) { return renumber[e[0]] >= 0 && renumber[e[1]] >= 0; };
  for (const auto& e : tri_boundary)
    if (in_domain(e))
      loop_of[find(static_cast<std::uint32_t>(renumber[e[0]]))] = find(static_cast<std::uint32_t>(renumber[e[1]]));
  // A seed just across one edge would be lost to any later change of the boundary: curve
  // resampling puts chords up to the Hausdorff tolerance inside the hole (a hole circle given as a
  // polygon of 400 vertices lost its resampling that way). So each seed goes half-way across the
  // hole along the inward normal of one of its edges: of up to 16 of the loop's edges, the one whose
  // point is furthest from every segment.
  std::vector<std::vector<std::size_t>> loop_edges(d.vertices.size());
  for (std::size_t k = 0; k < tri_boundary.size(); ++k)
    if (in_domain(tri_boundary[k])) loop_edges[find(static_cast<std::uint32_t>(renumber[tri_boundary[k][0]]))].push_back(k);
  for (const std::vector<std::size_t>& loop : loop_edges) {
    if (loop.empty()) continue;
    const std::size_t step = std::max<std::size_t>(1, loop.size() / 16);
    double best_clearance = 0.0;
    Vec2 best{0, 0};
    for (std::size_t k = 0; k < loop.size(); k += step) {
      const Vec2 p = mesh.vertices[tri_boundary[loop[k]][0]], q = mesh.vertices[tri_boundary[loop[k]][1]];
      const Vec2 right = Vec2(q.y() - p.y(), p.x() - q.x()).normalized();
      const Vec2 from = 0.5 * (p + q);
      const double depth = ray_depth(d, from, right);  // to the first segment the ray meets
      if (!std::isfinite(depth)) continue;            // out to infinity: the outer boundary
      const Vec2 probe = from + 0.5 * depth * right;
      const double clearance = distance_to_segments(d, probe);
      if (!(clearance > best_clearance)) continue;
      if (!enclosed_by_segments(d, probe)) break;  // outside every loop: the outer boundary, no hole
      best_clearance = clearance;
      best = probe;
    }
    if (best_clearance > 0.0) d.holes.push_back(best);
  }
  return d;
}

}  // namespace bitemesh
