// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/io/mesh_formats.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>

#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/io/svg.hpp"
#include "io/gmsh_binary.hpp"
#include "io/huge_pages.hpp"
#include "io/node_index.hpp"
#include "io/text_tokens.hpp"
#include "io/text_writer.hpp"

namespace bitemesh {
namespace {

using detail::Real;
using detail::Tokens;

int ref_of(const std::vector<int>& refs, std::size_t i) { return i < refs.size() ? refs[i] : 0; }

std::vector<int> distinct(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// The header of a Gmsh 4 $Nodes or $Elements section: its block count (returned), then the item
// count and the range of tags, which the blocks give again.
long long block_count(Tokens& t, const std::string& blocks_name, const std::string& item) {
  const long long blocks = t.count(blocks_name);
  t.count(item + " count");
  t.integer("min " + item + " tag");
  t.integer("max " + item + " tag");
  return blocks;
}

}  // namespace

// --- Gmsh -----------------------------------------------------------------------------------

namespace {

// The 4.1 layout once, written as text (numbers separated by spaces, one item a line) or binary
// (each size_t as 8 bytes, each tag as a 4-byte int, each real as 8 bytes, in the machine's byte
// order, which the header's int 1 tells a reader).
struct TextEmit {
  detail::TextWriter& f;
  bool fresh = true;
  void sep() {
    if (!fresh) f << ' ';
    fresh = false;
  }
  void size(std::size_t v) { sep(), f << v; }
  void tag(long long v) { sep(), f << v; }
  void real(double x) { sep(), f << Real{x}; }
  void eol() { f << '\n', fresh = true; }
  void open(std::string_view section) { f << '$' << section << '\n', fresh = true; }
  void close(std::string_view section) { f << "$End" << section << '\n', fresh = true; }
};

struct BinaryEmit {
  detail::TextWriter& f;
  template <class T>
  void raw(T v) {
    f.bytes<sizeof v>(&v);
  }
  void size(std::size_t v) { raw(static_cast<std::uint64_t>(v)); }
  void tag(long long v) { raw(static_cast<std::int32_t>(v)); }
  void real(double x) { raw(x); }
  void eol() {}
  void open(std::string_view section) { f << '$' << section << '\n'; }
  void close(std::string_view section) { f << "\n$End" << section << '\n'; }
};

// 4.1: one curve entity per edge reference, one surface entity per triangle reference; each
// entity carries its reference as its physical tag.
template <class Emit>
void emit_gmsh41(const Mesh& m, const std::vector<int>& edge_refs, const std::vector<int>& tri_refs, Emit& out) {
  const std::vector<int> surfaces = distinct(tri_refs), curves = distinct(edge_refs);
  Vec2 lo(0, 0), hi(0, 0);
  if (!m.vertices.empty()) {
    lo = hi = m.vertices[0];
    for (const Vec2& p : m.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  out.open("Entities");
  out.size(0), out.size(curves.size()), out.size(surfaces.size()), out.size(0), out.eol();
  for (const std::vector<int>* kind : {&curves, &surfaces})
    for (std::size_t c = 0; c < kind->size(); ++c) {
      out.tag(static_cast<long long>(c + 1));
      for (const double x : {lo.x(), lo.y(), 0.0, hi.x(), hi.y(), 0.0}) out.real(x);
      out.size(1), out.tag((*kind)[c]), out.size(0), out.eol();
    }
  out.close("Entities");
  out.open("Nodes");
  out.size(1), out.size(m.vertices.size()), out.size(1), out.size(m.vertices.size()), out.eol();
  out.tag(2), out.tag(1), out.tag(0), out.size(m.vertices.size()), out.eol();
  for (std::size_t v = 0; v < m.vertices.size(); ++v) out.size(v + 1), out.eol();
  for (const Vec2& p : m.vertices) out.real(p.x()), out.real(p.y()), out.real(0.0), out.eol();
  out.close("Nodes");
  out.open("Elements");
  const std::size_t total = m.e2v.size() + m.t2v.size();
  out.size(curves.size() + surfaces.size()), out.size(total), out.size(1), out.size(total), out.eol();
  std::size_t id = 1;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    std::size_t n = 0;
    for (int r : edge_refs) n += r == curves[c];
    out.tag(1), out.tag(static_cast<long long>(c + 1)), out.tag(1), out.size(n), out.eol();
    for (std::size_t e = 0; e < m.e2v.size(); ++e)
      if (edge_refs[e] == curves[c]) out.size(id++), out.size(m.e2v[e][0] + 1), out.size(m.e2v[e][1] + 1), out.eol();
  }
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    std::size_t n = 0;
    for (int r : tri_refs) n += r == surfaces[s];
    out.tag(2), out.tag(static_cast<long long>(s + 1)), out.tag(2), out.size(n), out.eol();
    for (std::size_t t = 0; t < m.t2v.size(); ++t)
      if (tri_refs[t] == surfaces[s])
        out.size(id++), out.size(m.t2v[t][0] + 1), out.size(m.t2v[t][1] + 1), out.size(m.t2v[t][2] + 1), out.eol();
  }
  out.close("Elements");
}

}  // namespace

void write_gmsh(const Mesh& m, const std::string& path, GmshVersion version, bool overwrite) {
  std::vector<int> tri_refs(m.t2v.size()), edge_refs(m.e2v.size());
  for (std::size_t t = 0; t < m.t2v.size(); ++t) tri_refs[t] = ref_of(m.triangle_refs, t);
  for (std::size_t e = 0; e < m.e2v.size(); ++e) edge_refs[e] = ref_of(m.edge_refs, e);
  write_file_atomically(path, [&](std::ostream& os) {
    detail::TextWriter f(os);
    if (version == GmshVersion::k22) {
      f << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << m.vertices.size() << "\n";
      for (std::size_t v = 0; v < m.vertices.size(); ++v)
        f << v + 1 << ' ' << Real{m.vertices[v].x()} << ' ' << Real{m.vertices[v].y()} << " 0\n";
      f << "$EndNodes\n$Elements\n" << m.e2v.size() + m.t2v.size() << "\n";
      std::size_t id = 1;
      for (std::size_t e = 0; e < m.e2v.size(); ++e)
        f << id++ << " 1 2 " << edge_refs[e] << ' ' << edge_refs[e] << ' ' << m.e2v[e][0] + 1 << ' ' << m.e2v[e][1] + 1 << '\n';
      for (std::size_t t = 0; t < m.t2v.size(); ++t)
        f << id++ << " 2 2 " << tri_refs[t] << ' ' << tri_refs[t] << ' ' << m.t2v[t][0] + 1 << ' ' << m.t2v[t][1] + 1 << ' '
          << m.t2v[t][2] + 1 << '\n';
      f << "$EndElements\n";
    } else if (version == GmshVersion::k41) {
      f << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
      TextEmit out{f};
      emit_gmsh41(m, edge_refs, tri_refs, out);
    } else {
      f << "$MeshFormat\n4.1 1 8\n";
      BinaryEmit out{f};
      out.tag(1);
      f << "\n$EndMeshFormat\n";
      emit_gmsh41(m, edge_refs, tri_refs, out);
    }
    f.flush();
  }, overwrite);
}

Mesh read_gmsh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput("cannot open the file for reading", {path, 0, ""});
  return parse_gmsh(in, path);
}

namespace {

// Whether the file starts "$MeshFormat" then a format line whose file type is 1 (binary data). The
// stream is left where it was.
bool is_binary_gmsh(std::istream& in) {
  const std::istream::pos_type start = in.tellg();
  if (start == std::istream::pos_type(-1)) return false;
  char head[96] = {};
  in.read(head, sizeof head - 1);
  in.clear();
  in.seekg(start);
  std::string_view h(head);
  while (!h.empty() && (h.front() == ' ' || h.front() == '\n' || h.front() == '\r' || h.front() == '\t')) h.remove_prefix(1);
  if (!h.starts_with("$MeshFormat")) return false;
  h.remove_prefix(11);
  while (!h.empty() && (h.front() == '\n' || h.front() == '\r' || h.front() == ' ')) h.remove_prefix(1);
  const std::size_t space = h.find(' ');
  return space != std::string_view::npos && h.substr(space + 1).starts_with("1 ");
}

}  // namespace

// Whether the first thing in the file is a digit: FreeFem's .msh ("nv nt nbe"), not Gmsh's.
bool is_freefem_msh(std::istream& in) {
  const std::istream::pos_type start = in.tellg();
  if (start == std::istream::pos_type(-1)) return false;
  char c = 0;
  while (in.get(c) && (c == ' ' || c == '\n' || c == '\r' || c == '\t')) {
  }
  in.clear();
  in.seekg(start);
  return c >= '0' && c <= '9';
}

// FreeFem's own .msh (savemesh(Th, "x.msh")): "nv nt nbe", then nv lines "x y label", nt lines
// "i j k region", nbe lines "i j label" (1-based).
Mesh parse_freefem_msh(std::istream& in, const std::string& path) {
  Tokens t(in, path);
  Mesh m;
  m.source = path;
  const long long nv = t.count("the vertex count"), nt = t.count("the triangle count"), nbe = t.count("the boundary edge count");
  detail::reserve_huge(m.vertices, t.reservation(nv, 6));
  detail::reserve_huge(m.vertex_refs, t.reservation(nv, 6));
  for (long long k = 0; k < nv; ++k) {
    const double x = t.real(detail::What{"vertex", k + 1, "x"}), y = t.real(detail::What{"vertex", k + 1, "y"});
    m.vertices.emplace_back(x, y);
    m.vertex_refs.push_back(static_cast<int>(t.integer(detail::What{"vertex", k + 1, "label"})));
  }
  detail::reserve_huge(m.t2v, t.reservation(nt, 8));
  detail::reserve_huge(m.triangle_refs, t.reservation(nt, 8));
  for (long long k = 0; k < nt; ++k) {
    std::array<std::uint32_t, 3> tri{};
    for (auto& v : tri) v = detail::vertex_index(t, nv, detail::What{"triangle", k + 1, "vertex"});
    m.t2v.push_back(tri);
    m.triangle_refs.push_back(static_cast<int>(t.integer(detail::What{"triangle", k + 1, "region"})));
  }
  for (long long k = 0; k < nbe; ++k) {
    const std::uint32_t a = detail::vertex_index(t, nv, detail::What{"boundary edge", k + 1, "vertex"});
    const std::uint32_t b = detail::vertex_index(t, nv, detail::What{"boundary edge", k + 1, "vertex"});
    m.e2v.push_back({a, b});
    m.edge_refs.push_back(static_cast<int>(t.integer(detail::What{"boundary edge", k + 1, "label"})));
  }
  if (!t.done()) t.fail("more after the " + std::to_string(nbe) + " boundary edges that the header counts");
  return m;
}

Mesh parse_gmsh(std::istream& in, const std::string& path) {
  if (is_binary_gmsh(in)) return detail::parse_gmsh_binary(in, path);
  if (is_freefem_msh(in)) return parse_freefem_msh(in, path);
  Tokens t(in, path);
  Mesh m;
  m.source = path;
  double version = 0;
  std::map<std::pair<int, long long>, int> physical;  // (dim, entity tag) -> physical tag (4.1)
  detail::NodeIndex node_index;  // file node tag -> vertex
  auto set_node = [&](long long tag, std::uint32_t v) { node_index.set(tag, v, m.vertices.size()); };
  auto vertex_of = [&](long long tag) {
    const std::uint32_t v = node_index.find(tag);
    if (v == detail::NodeIndex::kUnset) t.fail("element refers to node " + std::to_string(tag) + ", which is not defined");
    return v;
  };
  auto skip_to_end = [&](const std::string& section) {
    while (t.word("$End" + section) != "$End" + section) {
    }
  };
  while (!t.done()) {
    const std::size_t sec_line = t.line();
    const std::string sec(t.word("a section"));
    if (version == 0 && sec != "$MeshFormat" && sec.size() > 1 && sec[0] == '$')
      throw InvalidInput(detail::quoted(sec) + " before $MeshFormat: not a Gmsh mesh (or its header is missing)",
                         {path, sec_line, ""});
    if (sec == "$MeshFormat") {
      version = t.real("the format version");
      const long long binary = t.integer("the file type");
      t.integer("the data size");
      if (binary != 0) t.fail("the file type must be 0 (ASCII) or 1 (binary), not " + std::to_string(binary));
      if (version != 2.2 && version != 4.1) t.fail("unsupported .msh version " + detail::format_real(version) + " (2.2 and 4.1 are)");
      skip_to_end("MeshFormat");
    } else if (sec == "$Entities" && version == 4.1) {
      const long long np = t.count("point count"), nc = t.count("curve count"), ns = t.count("surface count"),
                      nv = t.count("volume count");
      for (int dim = 0; dim < 4; ++dim) {
        const long long n = dim == 0 ? np : dim == 1 ? nc : dim == 2 ? ns : nv;
        for (long long k = 0; k < n; ++k) {
          const long long tag = t.integer("entity tag");
          for (int c = 0; c < (dim == 0 ? 3 : 6); ++c) t.real("bounding box");
          const long long nphys = t.count("physical tag count");
          for (long long p = 0; p < nphys; ++p) {
            const long long ph = t.integer("physical tag");
            if (p == 0) physical[{dim, tag}] = static_cast<int>(ph);
          }
          if (dim > 0) {
            const long long nb = t.count("bounding entity count");
            for (long long b = 0; b < nb; ++b) t.integer("bounding entity");
          }
        }
      }
      skip_to_end("Entities");
    } else if (sec == "$Nodes") {
      if (version == 2.2) {
        const long long n = t.count("node count");
        detail::reserve_huge(m.vertices, m.vertices.size() + t.reservation(n, 8));
        detail::reserve_huge(m.vertex_refs, m.vertex_refs.size() + t.reservation(n, 8));
        for (long long k = 0; k < n; ++k) {
          const long long tag = t.integer("node tag");
          const double x = t.real("x"), y = t.real("y");
          if (t.real("z") != 0.0) t.fail("node " + std::to_string(tag) + " has z != 0: not a planar mesh");
          set_node(tag, static_cast<std::uint32_t>(m.vertices.size()));
          m.vertices.emplace_back(x, y);
          m.vertex_refs.push_back(0);
        }
      } else {
        const long long blocks = block_count(t, "entity block count", "node");
        for (long long b = 0; b < blocks; ++b) {
          t.integer("entity dimension");
          t.integer("entity tag");
          if (t.integer("parametric flag") != 0) t.fail("parametric nodes are not supported");
          const long long n = t.count("nodes in block");
          detail::reserve_huge(m.vertices, m.vertices.size() + t.reservation(n, 8));
          detail::reserve_huge(m.vertex_refs, m.vertex_refs.size() + t.reservation(n, 8));
          std::vector<long long> tags;
          tags.reserve(t.reservation(n, 8));
          for (long long k = 0; k < n; ++k) tags.push_back(t.integer("node tag"));
          for (long long k = 0; k < n; ++k) {
            const double x = t.real("x"), y = t.real("y");
            if (t.real("z") != 0.0) t.fail("node " + std::to_string(tags[k]) + " has z != 0: not a planar mesh");
            set_node(tags[k], static_cast<std::uint32_t>(m.vertices.size()));
            m.vertices.emplace_back(x, y);
            m.vertex_refs.push_back(0);
          }
        }
      }
      skip_to_end("Nodes");
    } else if (sec == "$Elements") {
      auto add = [&](long long type, const std::array<long long, 4>& nodes, int ref) {
        if (type == 1) {
          m.e2v.push_back({vertex_of(nodes[0]), vertex_of(nodes[1])});
          m.edge_refs.push_back(ref);
        } else if (type == 2) {
          m.t2v.push_back({vertex_of(nodes[0]), vertex_of(nodes[1]), vertex_of(nodes[2])});
          m.triangle_refs.push_back(ref);
        }
      };
      auto nodes_of = [](long long type) -> int {
        switch (type) {
          case 1: return 2;
          case 2: return 3;
          case 3: return 4;
          case 15: return 1;
          default: return -1;
        }
      };
      if (version == 2.2) {
        const long long n = t.count("element count");
        for (long long k = 0; k < n; ++k) {
          t.integer("element tag");
          const long long type = t.integer("element type");
          const long long ntags = t.count("tag count");
          int ref = 0;
          for (long long g = 0; g < ntags; ++g) {
            const long long v = t.integer("tag");
            if (g == 0) ref = static_cast<int>(v);
          }
          const int nn = nodes_of(type);
          if (nn < 0) t.fail("unsupported element type " + std::to_string(type) + " (points, lines, triangles, quadrangles are read)");
          std::array<long long, 4> nodes{};
          for (int i = 0; i < nn; ++i) nodes[static_cast<std::size_t>(i)] = t.integer("element node");
          add(type, nodes, ref);
        }
      } else {
        const long long blocks = block_count(t, "element block count", "element");
        for (long long b = 0; b < blocks; ++b) {
          const long long dim = t.integer("entity dimension"), tag = t.integer("entity tag"), type = t.integer("element type");
          const long long n = t.count("elements in block");
          if (type == 2) {
            detail::reserve_huge(m.t2v, m.t2v.size() + t.reservation(n, 8));
            detail::reserve_huge(m.triangle_refs, m.triangle_refs.size() + t.reservation(n, 8));
          }
          const auto ph = physical.find({static_cast<int>(dim), tag});
          const int ref = ph != physical.end() ? ph->second : static_cast<int>(tag);
          const int nn = nodes_of(type);
          if (nn < 0) t.fail("unsupported element type " + std::to_string(type));
          std::array<long long, 4> nodes{};
          for (long long k = 0; k < n; ++k) {
            t.integer("element tag");
            for (int i = 0; i < nn; ++i) nodes[static_cast<std::size_t>(i)] = t.integer("element node");
            add(type, nodes, ref);
          }
        }
      }
      skip_to_end("Elements");
    } else if (sec.size() > 1 && sec[0] == '$') {
      skip_to_end(sec.substr(1));  // $PhysicalNames, $NodeData, ...: not needed
    } else {
      t.fail("expected a $Section, found " + detail::quoted(sec));
    }
  }
  if (version == 0) throw InvalidInput("no $MeshFormat section: not a Gmsh mesh", {path, 0, ""});
  return m;
}

// --- VTK ------------------------------------------------------------------------------------

void write_vtu(const Mesh& m, const CellFields& fields, const std::string& path, bool overwrite) {
  for (const auto& [name, values] : fields)
    if (values.size() != m.t2v.size())
      throw InvalidInput("cell field '" + name + "' has " + std::to_string(values.size()) + " values for " +
                         std::to_string(m.t2v.size()) + " triangles");
  write_file_atomically(path, [&](std::ostream& os) {
    detail::TextWriter f(os);
    f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << m.vertices.size() << "\" NumberOfCells=\"" << m.t2v.size() << "\">\n"
      << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Vec2& p : m.vertices) f << Real{p.x()} << ' ' << Real{p.y()} << " 0\n";
    f << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (const auto& t : m.t2v) f << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    f << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < m.t2v.size(); ++t) f << 3 * (t + 1) << '\n';
    f << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < m.t2v.size(); ++t) f << "5\n";  // VTK_TRIANGLE
    f << "</DataArray>\n</Cells>\n<CellData>\n<DataArray type=\"Int32\" Name=\"ref\" format=\"ascii\">\n";
    for (std::size_t t = 0; t < m.t2v.size(); ++t) f << ref_of(m.triangle_refs, t) << '\n';
    f << "</DataArray>\n";
    for (const auto& [name, values] : fields) {
      f << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
      for (double x : values) f << Real{x} << '\n';
      f << "</DataArray>\n";
    }
    f << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    f.flush();
  }, overwrite);
}

// --- Triangle ---------------------------------------------------------------------------------

void write_triangle_files(const Mesh& m, const std::string& base, bool overwrite) {
  write_file_atomically(base + ".node", [&](std::ostream& os) {
    detail::TextWriter f(os);
    f << m.vertices.size() << " 2 0 1\n";
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      f << v + 1 << ' ' << Real{m.vertices[v].x()} << ' ' << Real{m.vertices[v].y()} << ' ' << ref_of(m.vertex_refs, v) << '\n';
    f.flush();
  }, overwrite);
  write_file_atomically(base + ".ele", [&](std::ostream& os) {
    detail::TextWriter f(os);
    f << m.t2v.size() << " 3 1\n";
    for (std::size_t t = 0; t < m.t2v.size(); ++t)
      f << t + 1 << ' ' << m.t2v[t][0] + 1 << ' ' << m.t2v[t][1] + 1 << ' ' << m.t2v[t][2] + 1 << ' ' << ref_of(m.triangle_refs, t) << '\n';
    f.flush();
  }, overwrite);
}

void write_mesh(const Mesh& m, const std::string& path, const CellFields& fields, const WriteOptions& options) {
  const bool overwrite = options.overwrite;
  if (path.ends_with(".mesh")) return write_medit_mesh(m, path, overwrite, options.medit_version);
  if (path.ends_with(".meshb")) return write_meshb(m, path, options.medit_version, overwrite);
  if (path.ends_with(".msh")) return write_gmsh(m, path, options.msh_binary ? GmshVersion::k41Binary : GmshVersion::k41, overwrite);
  if (path.ends_with(".vtu")) return write_vtu(m, fields, path, overwrite);
  if (path.ends_with(".node")) return write_triangle_files(m, path.substr(0, path.size() - 5), overwrite);
  if (path.ends_with(".svg")) {
    SvgOptions o;
    o.overwrite = overwrite;
    o.title = m.source;
    o.window = options.svg_window;
    const auto q = fields.find("quality");
    return write_svg(m.vertices, m.t2v, q != fields.end() ? q->second : std::span<const double>(), m.e2v, path, o);
  }
  throw InvalidInput("unknown output format: use .mesh, .meshb, .msh, .vtu, .node or .svg", {path, 0, ""});
}

}  // namespace bitemesh
