// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/io/poly_io.hpp"

#include "bitemesh/core/io/atomic_file.hpp"
#include "io/text_tokens.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string_view>
#include <vector>

namespace bitemesh {
namespace {

using detail::kMaxCount;
using detail::kMaxReserve;

// A line-oriented tokenizer that drops comments and blank lines and remembers line numbers.
class Records {
 public:
  Records(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

  /// Next non-empty record; false at end of input.
  bool next() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
      tokens_.clear();
      std::size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        const std::size_t j = i;
        while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        if (i > j) tokens_.push_back(line.substr(j, i - j));
      }
      if (!tokens_.empty()) return true;
    }
    return false;
  }

  /// Like next(), but a missing record is an error describing what was expected.
  void expect(const std::string& what) {
    if (!next()) fail("unexpected end of file: expected " + what, line_no_);
  }

  std::size_t size() const { return tokens_.size(); }
  std::size_t line() const { return line_no_; }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(const std::string& reason, std::size_t line) const {
    throw InvalidInput(reason, {name_, line, ""});
  }

  void need(std::size_t n, const std::string& what) const {
    if (tokens_.size() < n)
      fail(what + ": expected " + std::to_string(n) + " values, found " + std::to_string(tokens_.size()), line_no_);
  }

  double real(std::size_t i, const char* what) const {
    const std::string& t = tokens_.at(i);
    double v = 0.0;
    if (const std::string why = detail::real_problem(t, v); !why.empty()) fail(std::string(what) + " " + why, line_no_);
    return v;
  }

  long long integer(std::size_t i, const char* what) const {
    const std::string& t = tokens_.at(i);
    long long v = 0;
    if (const std::string why = detail::integer_problem(t, v); !why.empty()) fail(std::string(what) + " " + why, line_no_);
    return v;
  }

  long long count(std::size_t i, const char* what) const {
    const long long v = integer(i, what);
    if (v < 0 || v > kMaxCount) fail(std::string(what) + " " + std::to_string(v) + " is out of range", line_no_);
    return v;
  }

 private:
  std::istream& in_;
  std::string name_;
  std::vector<std::string> tokens_;
  std::size_t line_no_ = 0;
};

// Reads the vertex section (header already parsed into n, attributes, markers). Returns the base
// (0 or 1) of the numbering.
int read_vertices(Records& r, Domain& d, long long n, long long attributes, long long markers) {
  d.vertices.reserve(std::min<std::size_t>(n, kMaxReserve));
  int base = 0;
  for (long long k = 0; k < n; ++k) {
    r.expect("vertex " + std::to_string(k + 1) + " of " + std::to_string(n));
    r.need(static_cast<std::size_t>(3 + attributes + markers), "vertex " + std::to_string(k + 1));
    const long long id = r.integer(0, "vertex number");
    if (k == 0) {
      if (id != 0 && id != 1) r.fail("the first vertex must be numbered 0 or 1, not " + std::to_string(id), r.line());
      base = static_cast<int>(id);
    } else if (id != k + base) {
      r.fail("vertex number " + std::to_string(id) + " out of sequence: expected " + std::to_string(k + base), r.line());
    }
    d.vertices.emplace_back(r.real(1, "x coordinate"), r.real(2, "y coordinate"));
    d.vertex_markers.push_back(markers ? static_cast<int>(r.integer(static_cast<std::size_t>(3 + attributes), "vertex marker")) : 0);
    d.vertex_lines.push_back(r.line());
  }
  return base;
}

void read_node_header(Records& r, long long& n, long long& attributes, long long& markers, const char* what) {
  r.expect(std::string("the ") + what + " header: #vertices dimension #attributes #markers");
  r.need(1, what);
  n = r.count(0, "vertex count");
  const long long dim = r.size() > 1 ? r.integer(1, "dimension") : 2;
  if (dim != 2) r.fail("dimension must be 2, not " + std::to_string(dim), r.line());
  attributes = r.size() > 2 ? r.count(2, "attribute count") : 0;
  markers = r.size() > 3 ? r.count(3, "boundary marker count") : 0;
  if (markers > 1) r.fail("boundary marker count must be 0 or 1, not " + std::to_string(markers), r.line());
}

}  // namespace

Domain parse_poly(std::istream& in, const std::string& name) {
  Records r(in, name);
  Domain d;
  d.source = name;
  long long nv = 0, attributes = 0, markers = 0;
  read_node_header(r, nv, attributes, markers, ".poly");
  int base = 0;
  if (nv > 0) {
    base = read_vertices(r, d, nv, attributes, markers);
  } else {
    // Vertices in NAME.node.
    const std::string node = (name.size() > 5 && name.ends_with(".poly") ? name.substr(0, name.size() - 5) : name) + ".node";
    std::ifstream f(node);
    if (!f) r.fail("the vertex count is 0, so the vertices must be in " + node + ", which cannot be read", r.line());
    Records nr(f, node);
    long long n2 = 0, a2 = 0, m2 = 0;
    read_node_header(nr, n2, a2, m2, ".node");
    base = read_vertices(nr, d, n2, a2, m2);
    d.source = name + " (vertices from " + node + ")";
  }
  r.expect("the segment header: #segments #markers");
  const long long ns = r.count(0, "segment count");
  const long long smarkers = r.size() > 1 ? r.count(1, "segment marker count") : 0;
  if (smarkers > 1) r.fail("segment marker count must be 0 or 1, not " + std::to_string(smarkers), r.line());
  d.segments.reserve(std::min<std::size_t>(ns, kMaxReserve));
  const auto nverts = static_cast<long long>(d.vertices.size());
  for (long long k = 0; k < ns; ++k) {
    r.expect("segment " + std::to_string(k + 1) + " of " + std::to_string(ns));
    r.need(static_cast<std::size_t>(3 + smarkers), "segment " + std::to_string(k + 1));
    std::array<std::uint32_t, 2> ends{};
    for (int e = 0; e < 2; ++e) {
      const long long v = r.integer(1 + e, "segment endpoint") - base;
      if (v < 0 || v >= nverts)
        r.fail("segment endpoint " + std::to_string(v + base) + " is not a vertex (vertices are numbered " +
                   std::to_string(base) + " to " + std::to_string(nverts - 1 + base) + ")",
               r.line());
      ends[e] = static_cast<std::uint32_t>(v);
    }
    d.segments.push_back(ends);
    d.segment_markers.push_back(smarkers ? static_cast<int>(r.integer(3, "segment marker")) : 0);
    d.segment_lines.push_back(r.line());
  }
  r.expect("the hole header: #holes");
  const long long nh = r.count(0, "hole count");
  for (long long k = 0; k < nh; ++k) {
    r.expect("hole " + std::to_string(k + 1) + " of " + std::to_string(nh));
    r.need(3, "hole");
    d.holes.emplace_back(r.real(1, "hole x"), r.real(2, "hole y"));
    d.hole_lines.push_back(r.line());
  }
  if (r.next()) {  // optional regional attributes
    const long long nr = r.count(0, "region count");
    for (long long k = 0; k < nr; ++k) {
      r.expect("region " + std::to_string(k + 1) + " of " + std::to_string(nr));
      r.need(4, "region");
      Domain::Region reg;
      reg.point = Vec2(r.real(1, "region x"), r.real(2, "region y"));
      const double tag = r.real(3, "region attribute");
      if (tag != std::floor(tag) || std::abs(tag) > 1e9) r.fail("region attribute must be an integer tag", r.line());
      reg.tag = static_cast<int>(tag);
      reg.max_area = r.size() > 4 ? r.real(4, "region maximum area") : -1.0;
      d.regions.push_back(reg);
    }
  }
  return d;
}

Domain read_poly(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InvalidInput("cannot open the file for reading", {path, 0, ""});
  return parse_poly(f, path);
}

void write_poly(const Domain& d, const std::string& path) {
  write_file_atomically(path, [&](std::ostream& f) {
    char buf[96];
    f << "# written by bitemesh from " << d.source << "\n" << d.vertices.size() << " 2 0 1\n";
    for (std::size_t v = 0; v < d.vertices.size(); ++v) {
      std::snprintf(buf, sizeof buf, "%zu %.17g %.17g %d\n", v + 1, d.vertices[v].x(), d.vertices[v].y(),
                    v < d.vertex_markers.size() ? d.vertex_markers[v] : 0);
      f << buf;
    }
    f << d.segments.size() << " 1\n";
    for (std::size_t s = 0; s < d.segments.size(); ++s)
      f << s + 1 << ' ' << d.segments[s][0] + 1 << ' ' << d.segments[s][1] + 1 << ' '
        << (s < d.segment_markers.size() ? d.segment_markers[s] : 0) << '\n';
    f << d.holes.size() << '\n';
    for (std::size_t h = 0; h < d.holes.size(); ++h) {
      std::snprintf(buf, sizeof buf, "%zu %.17g %.17g\n", h + 1, d.holes[h].x(), d.holes[h].y());
      f << buf;
    }
    f << d.regions.size() << '\n';
    for (std::size_t r = 0; r < d.regions.size(); ++r) {
      std::snprintf(buf, sizeof buf, "%zu %.17g %.17g %d %.17g\n", r + 1, d.regions[r].point.x(), d.regions[r].point.y(),
                    d.regions[r].tag, d.regions[r].max_area);
      f << buf;
    }
  });
}

}  // namespace bitemesh
