// SPDX-License-Identifier: BSD-3-Clause
// Binary Medit files, .meshb and .solb (the Gamma Mesh Format that libMeshb reads and writes;
// medit_io.hpp). The layout, as the format's documentation gives it:
//   int32 1 (the byte order: a reader that sees 16777216 swaps every word), int32 version;
//   then records: int32 keyword code, the absolute offset of the next record (int32 for versions
//   1 and 2, int64 for 3 and 4), and for the keywords that have lines their count (int32, int64 for
//   version 4), for a solution keyword its number of types and the types (int32 each), then the
//   lines. Reals are float32 in version 1 and float64 otherwise; integers int32 up to version 3 and
//   int64 in 4. Dimension is one int32; End (code 54) ends the file.
// Keywords bitemesh does not use are skipped through their next-record offset. Every count is
// checked against the bytes the file has left before anything is allocated for it.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "io/huge_pages.hpp"
#include "io/byte_reader.hpp"
#include "io/sol_select.hpp"
#include "io/text_writer.hpp"

namespace bitemesh {
namespace {

enum Keyword : std::int32_t {
  kDimension = 3,
  kVertices = 4,
  kEdges = 5,
  kTriangles = 6,
  kCorners = 13,
  kRequiredVertices = 15,
  kRequiredEdges = 16,
  kEnd = 54,
  kSolAtVertices = 62,
};

// The byte reader with the Medit header read: its byte order and version.
class BinaryReader : public detail::ByteReader {
 public:
  BinaryReader(std::istream& in, const std::string& name) : ByteReader(in, name) {
    const std::uint32_t code = u32("the byte-order word");
    if (code == 0x01000000u) {
      set_swap(true);
    } else if (code != 1u) {
      fail("not a binary Medit file (its first word is " + std::to_string(code) + ", not 1)");
    }
    version_ = static_cast<int>(u32("the version"));
    if (version_ < 1 || version_ > 4) fail("unsupported binary Medit version " + std::to_string(version_) + " (1 to 4 are)");
  }

  int version() const { return version_; }
  std::int64_t integer(const char* what) {
    return version_ == 4 ? static_cast<std::int64_t>(u64(what)) : static_cast<std::int32_t>(u32(what));
  }
  double real(const char* what) {
    if (version_ == 1) return static_cast<double>(std::bit_cast<float>(u32(what)));
    return std::bit_cast<double>(u64(what));
  }
  std::uint64_t offset(const char* what) { return version_ >= 3 ? u64(what) : u32(what); }
  std::size_t int_size() const { return version_ == 4 ? 8 : 4; }
  std::size_t real_size() const { return version_ == 1 ? 4 : 8; }

  // A line count, checked against what the file can hold at `line_bytes` a line.
  std::size_t count(const std::string& keyword, std::size_t line_bytes) {
    const std::int64_t n = integer("a line count");
    if (n < 0) fail(keyword + " count " + std::to_string(n) + " is negative");
    if (static_cast<std::uint64_t>(n) > left() / line_bytes)
      fail("truncated: " + keyword + " declares " + std::to_string(n) + " lines of " + std::to_string(line_bytes) +
           " bytes, the file has " + std::to_string(left()) + " left");
    return static_cast<std::size_t>(n);
  }

  void jump(std::uint64_t to, const std::string& keyword) {
    if (to <= position() || to > size())
      fail("keyword " + keyword + ": its next-record offset " + std::to_string(to) + " is not after it in the file");
    seek(to);
  }

 private:
  int version_ = 0;
};

// Calls f.template operator()<Real, Int, Swap>() for the file's reals, integers and byte order:
// the hot loops are compiled once for each layout instead of branching on it per word.
template <class F>
void with_layout(const BinaryReader& r, F&& f) {
  const bool s = r.swapped();
  switch (r.version()) {
    case 1: return s ? f.template operator()<float, std::int32_t, true>() : f.template operator()<float, std::int32_t, false>();
    case 4: return s ? f.template operator()<double, std::int64_t, true>() : f.template operator()<double, std::int64_t, false>();
    default: return s ? f.template operator()<double, std::int32_t, true>() : f.template operator()<double, std::int32_t, false>();
  }
}

// The message for a line of `corners` vertex indices at byte `at` of which one is not 1 to nv.
template <class Int, bool Swap>
[[noreturn]] void bad_index(const BinaryReader& r, const unsigned char* p, std::size_t corners, std::int64_t nv, std::size_t at,
                            const char* what) {
  for (std::size_t c = 0; c < corners; ++c) {
    const auto v = static_cast<std::int64_t>(detail::load<Int, Swap>(p + c * sizeof(Int)));
    if (v < 1 || v > nv)
      r.fail_at(at + c * sizeof(Int), std::string(what) + " " + std::to_string(v) + " is not a vertex (the mesh has " +
                                          std::to_string(nv) + " vertices, numbered from 1)");
  }
  r.fail_at(at, std::string(what) + ": a bad index");  // not reached: one of them is out of range
}

std::uint32_t index_of(BinaryReader& r, std::int64_t nv, const char* what) {
  const std::int64_t v = r.integer(what);
  if (v < 1 || v > nv)
    r.fail(std::string(what) + " " + std::to_string(v) + " is not a vertex (the mesh has " + std::to_string(nv) + " vertices, numbered from 1)");
  return static_cast<std::uint32_t>(v - 1);
}

// Walks the records; `on` gets each known keyword with its next-record offset and returns true if
// it read the record's content, false to skip it.
template <class On>
void records(BinaryReader& r, int& dim, On&& on) {
  for (;;) {
    const auto kw = static_cast<std::int32_t>(r.u32("a keyword code"));
    const std::uint64_t next = r.offset("the next-record offset");
    if (kw == kEnd) return;
    if (kw == kDimension) {
      const auto d = static_cast<std::int32_t>(r.u32("the dimension"));
      if (d != 2 && d != 3) r.fail("dimension must be 2 (or 3 with z = 0), not " + std::to_string(d));
      dim = d;
      continue;
    }
    if (!on(kw)) {
      if (next == 0) return;  // a last record without End
      r.jump(next, "code " + std::to_string(kw));
    }
  }
}

}  // namespace

namespace {

std::ifstream open_binary(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InvalidInput("cannot open the file for reading", {path, 0, ""});
  return f;
}

}  // namespace

Mesh read_meshb(const std::string& path) {
  std::ifstream f = open_binary(path);
  return parse_meshb(f, path);
}

SolValues read_solb_values(const std::string& path, std::size_t expected_vertices, const SolSelect& select) {
  std::ifstream f = open_binary(path);
  return parse_solb_values(f, path, expected_vertices, select);
}

Mesh parse_meshb(std::istream& in, const std::string& path) {
  BinaryReader r(in, path);
  Mesh m;
  m.source = path;
  int dim = 0;
  std::int64_t nv = -1;
  const std::size_t is = r.int_size(), rs = r.real_size();
  records(r, dim, [&](std::int32_t kw) {
    if (kw != kVertices && kw != kEdges && kw != kTriangles && kw != kCorners && kw != kRequiredVertices && kw != kRequiredEdges)
      return false;
    if (dim == 0) r.fail("keyword " + std::to_string(kw) + " before Dimension");
    if (kw != kVertices && nv < 0) r.fail("keyword " + std::to_string(kw) + " before Vertices");
    if (kw == kVertices) {
      const std::size_t line = static_cast<std::size_t>(dim) * rs + is;
      const std::size_t n = r.count("Vertices", line);
      nv = static_cast<std::int64_t>(n);
      detail::reserve_huge(m.vertices, n);
      detail::reserve_huge(m.vertex_refs, n);
      const std::size_t at = r.position();
      with_layout(r, [&]<class Real, class Int, bool Swap>() {
        r.items(n, line, "Vertices", [&](const unsigned char* p, std::size_t first, std::size_t k) {
          for (std::size_t i = 0; i < k; ++i, p += line) {
            const double x = detail::load<Real, Swap>(p), y = detail::load<Real, Swap>(p + sizeof(Real));
            const bool planar = dim == 2 || detail::load<Real, Swap>(p + 2 * sizeof(Real)) == Real(0);
            if (!planar || !std::isfinite(x) || !std::isfinite(y)) {
              r.fail_at(at + (first + i) * line, "vertex " + std::to_string(first + i + 1) +
                                                     (planar ? " is not finite" : " has z != 0: not a planar mesh"));
            }
            m.vertices.emplace_back(x, y);
            m.vertex_refs.push_back(static_cast<int>(detail::load<Int, Swap>(p + static_cast<std::size_t>(dim) * sizeof(Real))));
          }
        });
      });
    } else if (kw == kEdges || kw == kTriangles) {
      const bool edges = kw == kEdges;
      const std::size_t corners = edges ? 2 : 3, line = (corners + 1) * is;
      const std::size_t n = r.count(edges ? "Edges" : "Triangles", line);
      if (edges) {
        detail::reserve_huge(m.e2v, m.e2v.size() + n);
        detail::reserve_huge(m.edge_refs, m.edge_refs.size() + n);
      } else {
        detail::reserve_huge(m.t2v, m.t2v.size() + n);
        detail::reserve_huge(m.triangle_refs, m.triangle_refs.size() + n);
      }
      const std::size_t at = r.position();
      const auto nvu = static_cast<std::uint64_t>(nv);
      with_layout(r, [&]<class Real, class Int, bool Swap>() {
        r.items(n, line, edges ? "Edges" : "Triangles", [&](const unsigned char* p, std::size_t first, std::size_t k) {
          for (std::size_t i = 0; i < k; ++i, p += line) {
            std::array<std::uint32_t, 3> t{};
            bool ok = true;
            for (std::size_t c = 0; c < corners; ++c) {
              const auto v = static_cast<std::uint64_t>(static_cast<std::int64_t>(detail::load<Int, Swap>(p + c * sizeof(Int))));
              ok = ok && v - 1 < nvu;  // 1 to nv (0 and negatives wrap round)
              t[c] = static_cast<std::uint32_t>(v - 1);
            }
            if (!ok) bad_index<Int, Swap>(r, p, corners, nv, at + (first + i) * line, edges ? "edge vertex" : "triangle vertex");
            const int ref = static_cast<int>(detail::load<Int, Swap>(p + corners * sizeof(Int)));
            if (edges) {
              m.e2v.push_back({t[0], t[1]});
              m.edge_refs.push_back(ref);
            } else {
              m.t2v.push_back(t);
              m.triangle_refs.push_back(ref);
            }
          }
        });
      });
    } else if (kw == kRequiredEdges) {
      const std::size_t n = r.count("RequiredEdges", is);
      for (std::size_t k = 0; k < n; ++k) {
        const std::int64_t e = r.integer("a required edge");
        if (e < 1 || e > static_cast<std::int64_t>(m.e2v.size()))
          r.fail("required edge " + std::to_string(e) + " is not an edge (the mesh has " + std::to_string(m.e2v.size()) +
                 " edges before it, numbered from 1)");
        m.required_edges.push_back(static_cast<std::uint32_t>(e - 1));
      }
    } else {
      const std::size_t n = r.count(kw == kCorners ? "Corners" : "RequiredVertices", is);
      for (std::size_t k = 0; k < n; ++k) (kw == kCorners ? m.corners : m.required_vertices).push_back(index_of(r, nv, "entry"));
    }
    return true;
  });
  if (nv < 0) throw InvalidInput("no Vertices record", {path, 0, ""});
  return m;
}

SolValues parse_solb_values(std::istream& in, const std::string& path, std::size_t expected_vertices, const SolSelect& select) {
  BinaryReader r(in, path);
  SolValues out;
  int dim = 0;
  bool have = false;
  records(r, dim, [&](std::int32_t kw) {
    if (kw != kSolAtVertices) return false;
    if (have) r.fail("a second SolAtVertices record");
    if (dim != 2) r.fail("SolAtVertices needs Dimension 2 before it");
    const std::int64_t n = r.integer("SolAtVertices count");
    if (n < 0 || static_cast<std::uint64_t>(n) != expected_vertices)
      r.fail("has " + std::to_string(n) + " values but the mesh has " + std::to_string(expected_vertices) + " vertices");
    const std::uint32_t ntypes = r.u32("the number of solutions");
    if (ntypes < 1 || ntypes > 64) r.fail("the number of solutions must be 1 to 64, not " + std::to_string(ntypes));
    std::vector<int> types;
    std::size_t width = 0;  // values per vertex, all solutions
    for (std::uint32_t k = 0; k < ntypes; ++k) {
      const std::uint32_t type = r.u32("a solution type");
      if (detail::sol_width(type) == 0) r.fail("unknown solution type " + std::to_string(type) + " (1 to 4 are)");
      types.push_back(static_cast<int>(type));
      width += detail::sol_width(type);
    }
    std::string why;
    const std::size_t pick = detail::pick_solution(types, select, why);
    if (!why.empty()) r.fail(why);
    const detail::SolPick layout = detail::pick_layout(types, pick, select, out);
    const std::size_t first = layout.first, per = layout.per;  // the values read within a vertex's values
    if (static_cast<std::uint64_t>(n) > r.left() / (width * r.real_size()))
      r.fail("truncated: SolAtVertices declares " + std::to_string(n) + " vertices, the file has " + std::to_string(r.left()) +
             " bytes left");
    detail::reserve_huge(out.values, static_cast<std::size_t>(n) * per);
    out.vertices = static_cast<std::size_t>(n);  // first_line 0: no lines in a binary file
    const std::size_t line = width * r.real_size();
    with_layout(r, [&]<class Real, class Int, bool Swap>() {
      r.items(static_cast<std::size_t>(n), line, "SolAtVertices", [&](const unsigned char* p, std::size_t, std::size_t k) {
        for (std::size_t i = 0; i < k; ++i, p += line)
          for (std::size_t c = first; c < first + per; ++c) out.values.push_back(detail::load<Real, Swap>(p + c * sizeof(Real)));
      });
    });
    have = true;
    return true;
  });
  if (!have) throw InvalidInput("no SolAtVertices record", {path, 0, ""});
  return out;
}

namespace {

// Writes the records of one binary file, version 1 to 4, in this machine's byte order.
class BinaryWriter {
 public:
  BinaryWriter(std::ostream& out, int version) : out_(out), version_(version) {
    if (version < 1 || version > 4) throw InvalidInput("binary Medit versions are 1 to 4, not " + std::to_string(version));
    u32(1);
    u32(static_cast<std::uint32_t>(version));
  }
  // A record's header: its code, the offset of the next record (known from `bytes` of content
  // after the header), and its line count unless it has none.
  void header(std::int32_t kw, std::uint64_t lines, bool has_lines, std::size_t content) {
    const std::size_t off = version_ >= 3 ? 8 : 4;
    const std::size_t count = has_lines ? (version_ == 4 ? 8 : 4) : 0;
    const std::uint64_t next = kw == kEnd ? 0 : written_ + 4 + off + count + content;
    if (version_ < 3 && next > std::numeric_limits<std::uint32_t>::max())
      throw InvalidInput("the file passes 4 GB: binary Medit versions 1 and 2 cannot hold it (use version 3 or 4)");
    u32(static_cast<std::uint32_t>(kw));
    version_ >= 3 ? u64(next) : u32(static_cast<std::uint32_t>(next));
    if (has_lines) integer(static_cast<std::int64_t>(lines));
  }
  void u32(std::uint32_t v) { put<4>(&v); }
  void u64(std::uint64_t v) { put<8>(&v); }
  void integer(std::int64_t v) {
    if (version_ == 4) return u64(static_cast<std::uint64_t>(v));
    if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::int32_t>::max()) too_wide(v);
    u32(static_cast<std::uint32_t>(static_cast<std::int32_t>(v)));
  }
  // Out of line, so that integer() stays small enough to inline.
  [[noreturn, gnu::cold, gnu::noinline]] void too_wide(std::int64_t v) const {
    throw InvalidInput("an index or reference " + std::to_string(v) + " does not fit binary Medit version " +
                       std::to_string(version_) + "'s 32 bits (use version 4)");
  }
  void real(double x) {
    if (version_ == 1) return u32(std::bit_cast<std::uint32_t>(static_cast<float>(x)));
    u64(std::bit_cast<std::uint64_t>(x));
  }
  std::size_t int_size() const { return version_ == 4 ? 8 : 4; }
  std::size_t real_size() const { return version_ == 1 ? 4 : 8; }
  void flush() { out_.flush(); }

 private:
  // A word of N bytes through the text writers' buffer (a fixed-size copy that inlines: a vector
  // insert per word made writing 1.6 times slower once it stopped being inlined).
  template <std::size_t N>
  void put(const void* p) {
    out_.bytes<N>(p);
    written_ += N;
  }

  detail::TextWriter out_;
  int version_;
  std::uint64_t written_ = 0;
};

}  // namespace

void write_meshb(const Mesh& m, const std::string& path, int version, bool overwrite) {
  write_file_atomically(path, [&](std::ostream& os) {
    BinaryWriter w(os, version);
    const std::size_t is = w.int_size(), rs = w.real_size();
    w.header(kDimension, 0, false, 4);
    w.u32(2);
    w.header(kVertices, m.vertices.size(), true, m.vertices.size() * (2 * rs + is));
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      w.real(m.vertices[v].x());
      w.real(m.vertices[v].y());
      w.integer(v < m.vertex_refs.size() ? m.vertex_refs[v] : 0);
    }
    if (!m.e2v.empty()) {
      w.header(kEdges, m.e2v.size(), true, m.e2v.size() * 3 * is);
      for (std::size_t e = 0; e < m.e2v.size(); ++e) {
        w.integer(m.e2v[e][0] + 1);
        w.integer(m.e2v[e][1] + 1);
        w.integer(e < m.edge_refs.size() ? m.edge_refs[e] : 0);
      }
    }
    w.header(kTriangles, m.t2v.size(), true, m.t2v.size() * 4 * is);
    for (std::size_t t = 0; t < m.t2v.size(); ++t) {
      for (const std::uint32_t v : m.t2v[t]) w.integer(static_cast<std::int64_t>(v) + 1);
      w.integer(t < m.triangle_refs.size() ? m.triangle_refs[t] : 0);
    }
    for (const auto& [kw, list] : {std::pair{kCorners, &m.corners}, std::pair{kRequiredVertices, &m.required_vertices},
                                   std::pair{kRequiredEdges, &m.required_edges}}) {
      if (list->empty()) continue;
      w.header(kw, list->size(), true, list->size() * is);
      for (const std::uint32_t v : *list) w.integer(static_cast<std::int64_t>(v) + 1);
    }
    w.header(kEnd, 0, false, 0);
    w.flush();
  }, overwrite);
}

void write_solb(std::span<const Metric> metrics, const std::string& path, int version, bool overwrite) {
  write_file_atomically(path, [&](std::ostream& os) {
    BinaryWriter w(os, version);
    w.header(kDimension, 0, false, 4);
    w.u32(2);
    w.header(kSolAtVertices, metrics.size(), true, 8 + metrics.size() * 3 * w.real_size());
    w.u32(1);  // one solution
    w.u32(3);  // a symmetric tensor: m11 m12 m22
    for (const Metric& m : metrics) {
      w.real(m(0, 0));
      w.real(m(0, 1));
      w.real(m(1, 1));
    }
    w.header(kEnd, 0, false, 0);
    w.flush();
  }, overwrite);
}

void write_solb_values(const SolValues& sol, const std::string& path, int version, bool overwrite) {
  detail::check_sol_values(sol, path);
  const std::vector<int> types = sol.types.empty() ? std::vector<int>{sol.type} : sol.types;
  const std::size_t width = sol.width();
  write_file_atomically(path, [&](std::ostream& os) {
    BinaryWriter w(os, version);
    w.header(kDimension, 0, false, 4);
    w.u32(2);
    w.header(kSolAtVertices, sol.vertices, true, 4 * (1 + types.size()) + sol.values.size() * w.real_size());
    w.u32(static_cast<std::uint32_t>(types.size()));
    for (const int t : types) w.u32(static_cast<std::uint32_t>(t));
    for (std::size_t i = 0; i < sol.vertices * width; ++i) w.real(sol.values[i]);
    w.header(kEnd, 0, false, 0);
    w.flush();
  }, overwrite);
}

}  // namespace bitemesh
