// SPDX-License-Identifier: BSD-3-Clause
// Gmsh MSH 4.1 with binary data (gmsh_binary.hpp). The layout, as Gmsh's documentation gives it
// and Debian's Gmsh 4.8 writes it (`gmsh -0 in.msh -o out.msh -format msh41 -bin`): the section
// names are text lines; $MeshFormat's "4.1 1 8" is followed by the int 1 (the byte order); inside
// the sections, counts and node or element tags are size_t (8 bytes), entity tags, dimensions,
// types and physical tags int (4 bytes), coordinates double; "\n$EndSection\n" closes each.
// $Entities gives each entity's physical tags (the references), $Nodes its blocks of tags then
// coordinates, $Elements its blocks of element tag and nodes. Other sections are skipped to their
// $End line. Every count is checked against the bytes left before anything is allocated for it.
#include "io/gmsh_binary.hpp"

#include <array>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "io/byte_reader.hpp"
#include "io/huge_pages.hpp"
#include "io/node_index.hpp"

namespace bitemesh::detail {
namespace {

int nodes_of(std::int32_t type) {
  switch (type) {
    case 1: return 2;   // line
    case 2: return 3;   // triangle
    case 3: return 4;   // quadrangle (skipped)
    case 15: return 1;  // point (skipped)
    default: return -1;
  }
}

class GmshBinary {
 public:
  GmshBinary(std::istream& in, const std::string& name) : r_(in, name) {}

  Mesh read() {
    m_.source = r_.name();
    if (next_line("$MeshFormat") != "$MeshFormat") r_.fail("not a Gmsh file: it does not start with $MeshFormat");
    const std::string format = r_.line("the format line");
    if (format.rfind("4.1 1 ", 0) != 0) r_.fail("'" + format + "': the binary reader reads MSH 4.1 with file type 1");
    if (format != "4.1 1 8") r_.fail("'" + format + "': the data size (size_t) must be 8");
    const std::uint32_t one = r_.u32("the byte-order int");
    if (one == 0x01000000u) r_.set_swap(true);
    else if (one != 1u) r_.fail("the byte-order int is " + std::to_string(one) + ", not 1");
    end_of("MeshFormat");
    for (;;) {
      const std::string sec = next_line("a section");
      if (sec.empty()) break;  // the end of the file
      if (sec == "$Entities") entities();
      else if (sec == "$Nodes") nodes();
      else if (sec == "$Elements") elements();
      else if (sec.size() > 1 && sec[0] == '$') skip_section(sec.substr(1));
      else r_.fail("expected a $Section, found '" + sec.substr(0, 32) + "'");
    }
    return std::move(m_);
  }

 private:
  // The next non-empty text line, or "" at the end of the file.
  std::string next_line(const char* what) {
    for (;;) {
      if (r_.left() == 0) return {};
      std::string s = r_.line(what);
      if (!s.empty()) return s;
    }
  }
  void end_of(const std::string& section) {
    const std::string e = next_line(("$End" + section).c_str());
    if (e != "$End" + section) r_.fail("expected $End" + section + ", found '" + e.substr(0, 32) + "'");
  }
  // A count of items of at least `item_bytes` each, checked against what the file has left.
  std::size_t count(const char* what, std::size_t item_bytes) {
    const std::uint64_t n = r_.u64(what);
    if (n > r_.left() / item_bytes)
      r_.fail(std::string("truncated: ") + what + " " + std::to_string(n) + " needs " + std::to_string(item_bytes) +
              " bytes each, the file has " + std::to_string(r_.left()) + " left");
    return static_cast<std::size_t>(n);
  }
  std::int32_t i32(const char* what) { return static_cast<std::int32_t>(r_.u32(what)); }

  void entities() {
    std::array<std::size_t, 4> n{};
    for (int dim = 0; dim < 4; ++dim) n[static_cast<std::size_t>(dim)] = count("entity count", 4 + 24 + 8);
    for (int dim = 0; dim < 4; ++dim)
      for (std::size_t k = 0; k < n[static_cast<std::size_t>(dim)]; ++k) {
        const std::int32_t tag = i32("entity tag");
        for (int c = 0; c < (dim == 0 ? 3 : 6); ++c) r_.f64("bounding box");
        const std::size_t nphys = count("physical tag count", 4);
        for (std::size_t p = 0; p < nphys; ++p) {
          const std::int32_t ph = i32("physical tag");
          if (p == 0) physical_[{dim, tag}] = ph;
        }
        if (dim > 0) {
          const std::size_t nb = count("bounding entity count", 4);
          for (std::size_t b = 0; b < nb; ++b) i32("bounding entity");
        }
      }
    end_of("Entities");
  }

  // The vertex of node `tag`, read at byte `at`.
  std::uint32_t vertex_of(std::uint64_t tag, std::size_t at) {
    const std::uint32_t v = nodes_.find(static_cast<std::int64_t>(tag));
    if (v == NodeIndex::kUnset) r_.fail_at(at, "an element refers to node " + std::to_string(tag) + ", which is not defined");
    return v;
  }

  void nodes() {
    const std::size_t blocks = count("node block count", 20);
    nodes_.reserve(count("node count", 32));
    r_.u64("min node tag"), r_.u64("max node tag");
    std::vector<std::uint64_t> tags;
    for (std::size_t b = 0; b < blocks; ++b) {
      i32("entity dimension"), i32("entity tag");
      if (i32("parametric flag") != 0) r_.fail("parametric nodes are not supported");
      const std::size_t n = count("nodes in block", 32);
      tags.resize(n);
      swapped([&]<bool Swap>() {
        r_.items(n, 8, "node tags", [&](const unsigned char* p, std::size_t first, std::size_t k) {
          for (std::size_t i = 0; i < k; ++i) tags[first + i] = load<std::uint64_t, Swap>(p + 8 * i);
        });
      });
      reserve_huge(m_.vertices, m_.vertices.size() + n);
      reserve_huge(m_.vertex_refs, m_.vertex_refs.size() + n);
      const std::size_t at = r_.position();
      swapped([&]<bool Swap>() {
        r_.items(n, 24, "node coordinates", [&](const unsigned char* p, std::size_t first, std::size_t k) {
          for (std::size_t i = 0; i < k; ++i, p += 24) {
            if (load<double, Swap>(p + 16) != 0.0)
              r_.fail_at(at + 24 * (first + i), "node " + std::to_string(tags[first + i]) + " has z != 0: not a planar mesh");
            nodes_.set(static_cast<std::int64_t>(tags[first + i]), static_cast<std::uint32_t>(m_.vertices.size()), m_.vertices.size());
            m_.vertices.emplace_back(load<double, Swap>(p), load<double, Swap>(p + 8));
            m_.vertex_refs.push_back(0);
          }
        });
      });
    }
    end_of("Nodes");
  }

  // Calls f.template operator()<Swap>() for the file's byte order: the hot loops are compiled for
  // each instead of testing it per word.
  template <class F>
  void swapped(F&& f) {
    return r_.swapped() ? f.template operator()<true>() : f.template operator()<false>();
  }

  void elements() {
    const std::size_t blocks = count("element block count", 20);
    count("element count", 16);
    r_.u64("min element tag"), r_.u64("max element tag");
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::int32_t dim = i32("entity dimension"), tag = i32("entity tag"), type = i32("element type");
      const int nn = nodes_of(type);
      if (nn < 0) r_.fail("unsupported element type " + std::to_string(type) + " (points, lines, triangles, quadrangles are read)");
      const std::size_t n = count("elements in block", 8 * static_cast<std::size_t>(1 + nn));
      const auto ph = physical_.find({dim, tag});
      const int ref = ph != physical_.end() ? ph->second : tag;
      if (type == 2) reserve_huge(m_.t2v, m_.t2v.size() + n), reserve_huge(m_.triangle_refs, m_.t2v.size() + n);
      const std::size_t line = 8 * static_cast<std::size_t>(1 + nn), at = r_.position();
      if (type != 1 && type != 2) {  // read past: points and quadrangles are not kept
        r_.items(n, line, "elements", [](const unsigned char*, std::size_t, std::size_t) {});
        continue;
      }
      swapped([&]<bool Swap>() {
        r_.items(n, line, "elements", [&](const unsigned char* p, std::size_t first, std::size_t k) {
          std::array<std::uint32_t, 3> v{};
          for (std::size_t i = 0; i < k; ++i, p += line) {
            for (int c = 0; c < nn; ++c) {
              const std::size_t word = 8 * static_cast<std::size_t>(1 + c);
              v[static_cast<std::size_t>(c)] = vertex_of(load<std::uint64_t, Swap>(p + word), at + (first + i) * line + word);
            }
            if (type == 1) {
              m_.e2v.push_back({v[0], v[1]});
              m_.edge_refs.push_back(ref);
            } else {
              m_.t2v.push_back(v);
              m_.triangle_refs.push_back(ref);
            }
          }
        });
      });
    }
    end_of("Elements");
  }

  // Skips to the line "$End<name>": a byte scan, since binary data has no lines.
  void skip_section(const std::string& name) {
    const std::string marker = "\n$End" + name;
    std::size_t matched = 1;  // just after the section's line: its '\n' counts
    for (;;) {
      if (r_.left() == 0) r_.fail("unexpected end of file: expected $End" + name);
      const char c = static_cast<char>(r_.peek());
      r_.skip_byte();
      matched = c == marker[matched] ? matched + 1 : (c == marker[0] ? 1 : 0);
      if (matched == marker.size()) break;
    }
    const std::string rest = r_.line("the end of the section");
    if (!rest.empty()) r_.fail("expected $End" + name + ", found '$End" + name + rest.substr(0, 32) + "'");
  }

  ByteReader r_;
  Mesh m_;
  std::map<std::pair<int, std::int32_t>, int> physical_;  // (dim, entity tag) -> physical tag
  NodeIndex nodes_;                                       // node tag -> vertex
};

}  // namespace

Mesh parse_gmsh_binary(std::istream& in, const std::string& name) { return GmshBinary(in, name).read(); }

}  // namespace bitemesh::detail
