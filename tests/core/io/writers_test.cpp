// SPDX-License-Identifier: BSD-3-Clause
// Tests of the writers: Medit .mesh/.sol round trips, atomic writes, the SVG picture.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/core/io/svg.hpp"

namespace bitemesh {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() : path(fs::temp_directory_path() / ("bitemesh_writers_" + std::to_string(::getpid()))) { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::size_t entries() const { return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
};

// The annulus triangulated (boundary points plus some inside), as a Mesh with its boundary edges.
Mesh annulus_mesh() {
  const Domain d = annulus(0.5, 1.0, 40);
  std::vector<Vec2> pts = d.vertices;
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1, 1);
  while (pts.size() < d.vertices.size() + 200) {
    const Vec2 p(u(g), u(g));
    if (p.norm() > 0.55 && p.norm() < 0.95) pts.push_back(p);
  }
  const ConstrainedTriangulation ct = constrained_delaunay(pts, d.segments, d.holes);
  Mesh m;
  m.source = "annulus";
  m.vertices = ct.tri.vertices;
  m.vertex_refs.assign(m.vertices.size(), 0);
  m.t2v = ct.tri.t2v;
  m.triangle_refs.assign(m.t2v.size(), 3);
  m.e2v = d.segments;
  m.edge_refs = d.segment_markers;
  m.corners = {0, 40};
  return m;
}

TEST(MeditWriter, RoundTrip) {
  const TempDir dir;
  const Mesh a = annulus_mesh();
  write_medit_mesh(a, dir.file("a.mesh"));
  const Mesh b = read_medit_mesh(dir.file("a.mesh"));
  EXPECT_EQ(a.vertices, b.vertices);  // shortest round trip: exactly
  EXPECT_EQ(a.t2v, b.t2v);
  EXPECT_EQ(a.e2v, b.e2v);
  EXPECT_EQ(a.edge_refs, b.edge_refs);
  EXPECT_EQ(a.triangle_refs, b.triangle_refs);
  EXPECT_EQ(a.corners, b.corners);
  // The written mesh bounds the same domain, with its hole found again.
  const Domain d = domain_from_mesh_boundary(b);
  EXPECT_NO_THROW(validate_domain(d));
  EXPECT_EQ(d.holes.size(), 1u);

  std::vector<Metric> metrics;
  for (const Vec2& p : a.vertices) metrics.push_back(metric_from_radii(0.1 + p.norm(), 0.01, std::atan2(p.y(), p.x())));
  write_medit_sol(metrics, dir.file("a.sol"));
  const auto back = read_medit_sol(dir.file("a.sol"), a.vertices.size());
  ASSERT_EQ(back.size(), metrics.size());
  for (std::size_t v = 0; v < metrics.size(); ++v) EXPECT_EQ(back[v], metrics[v]);
  EXPECT_EQ(dir.entries(), 2u);  // no temporary files left behind
}

// MeshVersionFormatted 1 (mmg2d's single-precision files): each real is the float nearest to it,
// written shortest, so a single-precision reader gets that float exactly; 2 keeps the double.
TEST(MeditWriter, VersionOneWritesTheNearestFloats) {
  const TempDir dir;
  Mesh m;
  m.vertices = {{0.1, 1.0 / 3.0}, {1.0, 0.0}, {0.0, 1e300}};  // 1e300 overflows a float: kept as the double
  m.t2v = {{0, 1, 2}};
  write_medit_mesh(m, dir.file("v1.mesh"), true, 1);
  std::ifstream in(dir.file("v1.mesh"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind("MeshVersionFormatted 1\n", 0), 0u);
  EXPECT_NE(text.find("\n0.1 0.33333334 0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n0 1e+300 0\n"), std::string::npos) << text;
  const Mesh b = read_medit_mesh(dir.file("v1.mesh"));
  EXPECT_EQ(static_cast<float>(b.vertices[0].y()), 1.0f / 3.0f);  // what a float reader gets
  EXPECT_EQ(b.vertices[2].y(), 1e300);
  std::vector<Metric> metrics(1, metric_from_radii(0.3, 0.07, 0.5));
  write_medit_sol(metrics, dir.file("v1.sol"), true, 1);
  const Metric back = read_medit_sol(dir.file("v1.sol"), 1)[0];
  for (int k = 0; k < 4; ++k) EXPECT_EQ(static_cast<float>(back(k / 2, k % 2)), static_cast<float>(metrics[0](k / 2, k % 2))) << k;
  EXPECT_THROW(write_medit_mesh(m, dir.file("v3.mesh"), true, 3), InvalidInput);
  EXPECT_EQ(dir.entries(), 2u);
}

// Doubles are written shortest round trip (std::to_chars), through a 1 MiB buffer: extremes read
// back to the same bits, 0.1 is written "0.1" (not %.17g's 0.10000000000000001), and a file of many
// buffers' length comes back whole.
TEST(MeditWriter, ShortestRoundTripThroughTheBuffer) {
  const TempDir dir;
  Mesh m;
  const std::vector<double> extremes = {0.1, 0.25, 1.0 / 3.0, -1e300, 1e-300, 4.9406564584124654e-324, -0.0, 123456789.125};
  for (std::size_t i = 0; i + 1 < extremes.size(); i += 2) m.vertices.emplace_back(extremes[i], extremes[i + 1]);
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-1, 1);
  while (m.vertices.size() < 120000) m.vertices.emplace_back(u(g), u(g) * 1e-7);
  m.vertex_refs.assign(m.vertices.size(), 5);
  for (std::uint32_t i = 0; i + 2 < m.vertices.size(); i += 3) m.t2v.push_back({i, i + 1, i + 2});
  m.triangle_refs.assign(m.t2v.size(), -7);
  write_medit_mesh(m, dir.file("b.mesh"));
  ASSERT_GT(fs::file_size(dir.file("b.mesh")), std::uintmax_t{3} << 20);
  const Mesh b = read_medit_mesh(dir.file("b.mesh"));
  ASSERT_EQ(b.vertices.size(), m.vertices.size());
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    ASSERT_TRUE(std::memcmp(&b.vertices[v], &m.vertices[v], sizeof(Vec2)) == 0) << "vertex " << v;  // bits, -0.0 too
  EXPECT_EQ(b.t2v, m.t2v);
  EXPECT_EQ(b.triangle_refs, m.triangle_refs);
  std::ifstream f(dir.file("b.mesh"));
  std::string line;
  for (int i = 0; i < 6; ++i) std::getline(f, line);  // past the 5 lines of the header
  EXPECT_EQ(line, "0.1 0.25 5");  // the first vertex
}

TEST(AtomicWrite, NeverClobbersOrLeavesPartialFiles) {
  const TempDir dir;
  const std::string path = dir.file("input.mesh");
  std::ofstream(path) << "precious";
  EXPECT_THROW(write_file_atomically(path, [](std::ostream& o) { o << "new"; }, /*overwrite=*/false), Error);
  std::stringstream kept;
  kept << std::ifstream(path).rdbuf();
  EXPECT_EQ(kept.str(), "precious");
  // A body that throws half-way leaves the old file and no temporary.
  EXPECT_THROW(write_file_atomically(path, [](std::ostream& o) {
    o << "half";
    throw Error("interrupted");
  }),
               Error);
  std::stringstream still;
  still << std::ifstream(path).rdbuf();
  EXPECT_EQ(still.str(), "precious");
  try {
    write_file_atomically(dir.path.string(), [](std::ostream& o) { o << "x"; });
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_file_atomically(dir.file("no/such/dir/x.mesh"), [](std::ostream& o) { o << "x"; }), Error);
  EXPECT_EQ(dir.entries(), 1u);
}


// What a SIGINT handler does half-way through a write: the temporary file is known while the body
// runs, remove_partial_outputs() deletes it, and the write then fails instead of renaming a file
// that is gone; the old file survives. Once a write ends, nothing is registered any more.
TEST(AtomicWrite, PartialOutputsCanBeRemovedFromASignalHandler) {
  const TempDir dir;
  const std::string path = dir.file("out.mesh");
  std::ofstream(path) << "old";
  EXPECT_EQ(partial_output_count(), 0u);
  std::size_t during = 0, files_during = 0, files_after_removal = 0;
  EXPECT_THROW(write_file_atomically(path, [&](std::ostream& o) {
    o << "partial";
    during = partial_output_count();
    files_during = dir.entries();
    remove_partial_outputs();
    files_after_removal = dir.entries();
  }),
               Error);
  EXPECT_EQ(during, 1u);
  EXPECT_EQ(files_during, 2u);  // out.mesh and its temporary
  EXPECT_EQ(files_after_removal, 1u);
  EXPECT_EQ(partial_output_count(), 0u);
  std::stringstream kept;
  kept << std::ifstream(path).rdbuf();
  EXPECT_EQ(kept.str(), "old");
  write_file_atomically(path, [](std::ostream& o) { o << "new"; });
  EXPECT_EQ(partial_output_count(), 0u);
  EXPECT_EQ(dir.entries(), 1u);
}
TEST(SvgWriter, DrawsEveryTriangleAndTheBoundary) {
  const TempDir dir;
  const Mesh m = annulus_mesh();
  std::vector<double> q(m.t2v.size());
  for (std::size_t t = 0; t < q.size(); ++t) q[t] = double(t) / double(q.size());
  write_svg(m.vertices, m.t2v, q, m.e2v, dir.file("a.svg"));
  std::stringstream s;
  s << std::ifstream(dir.file("a.svg")).rdbuf();
  const std::string svg = s.str();
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  std::size_t polygons = 0, lines = 0;
  for (std::size_t at = svg.find("<polygon"); at != std::string::npos; at = svg.find("<polygon", at + 1)) ++polygons;
  for (std::size_t at = svg.find("<line"); at != std::string::npos; at = svg.find("<line", at + 1)) ++lines;
  EXPECT_EQ(polygons, m.t2v.size());
  EXPECT_EQ(lines, m.e2v.size());
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

std::string slurp(const std::string& path) {
  std::stringstream s;
  s << std::ifstream(path).rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// What read_gmsh says of a file dir/bad.msh holding `bytes` (empty if it reads it).
std::string msh_error(const TempDir& dir, const std::string& bytes) {
  std::ofstream(dir.file("bad.msh"), std::ios::binary) << bytes;
  try {
    read_gmsh(dir.file("bad.msh"));
  } catch (const InvalidInput& e) {
    return std::string(e.what());
  }
  return std::string();
}

TEST(GmshFormat, RoundTripsInBothVersions) {
  const TempDir dir;
  Mesh a = annulus_mesh();
  for (std::size_t t = 0; t < a.t2v.size(); ++t) a.triangle_refs[t] = t % 3 == 0 ? 7 : 3;  // two regions
  for (GmshVersion v : {GmshVersion::k41, GmshVersion::k22, GmshVersion::k41Binary}) {
    const std::string path = dir.file(v == GmshVersion::k41 ? "a41.msh" : v == GmshVersion::k22 ? "a22.msh" : "a41b.msh");
    write_gmsh(a, path, v);
    const Mesh b = read_gmsh(path);
    EXPECT_EQ(a.vertices, b.vertices);
    ASSERT_EQ(a.e2v.size(), b.e2v.size());
    ASSERT_EQ(a.t2v.size(), b.t2v.size());
    // 4.1 groups elements by reference, so compare as multisets of (triangle, ref).
    auto tris = [](const Mesh& m) {
      std::vector<std::pair<std::array<std::uint32_t, 3>, int>> x;
      for (std::size_t t = 0; t < m.t2v.size(); ++t) x.emplace_back(m.t2v[t], m.triangle_refs[t]);
      std::sort(x.begin(), x.end());
      return x;
    };
    EXPECT_EQ(tris(a), tris(b));
    auto edges = [](const Mesh& m) {
      std::vector<std::pair<std::array<std::uint32_t, 2>, int>> x;
      for (std::size_t e = 0; e < m.e2v.size(); ++e) x.emplace_back(m.e2v[e], m.edge_refs[e]);
      std::sort(x.begin(), x.end());
      return x;
    };
    EXPECT_EQ(edges(a), edges(b));
  }
  EXPECT_NE(slurp(dir.file("a41.msh")).find("$Entities"), std::string::npos);
  EXPECT_EQ(slurp(dir.file("a41b.msh")).rfind("$MeshFormat\n4.1 1 8\n\x01\0\0\0\n$EndMeshFormat\n", 0), 0u);
}

// Gmsh's own binary MSH 4.1 (tests/data/dialects: point entities, nine node blocks, physical
// curves) reads as the same mesh as its text form of the same geometry, to Gmsh's 16 digits.
TEST(GmshFormat, GmshBinaryReadsAsItsTextForm) {
  const std::string dir = std::string(BITEMESH_TEST_DATA) + "/dialects/";
  const Mesh b = read_gmsh(dir + "gmsh_square_bin.msh"), t = read_gmsh(dir + "gmsh_square_ascii.msh");
  ASSERT_EQ(b.vertices.size(), t.vertices.size());
  ASSERT_GT(b.t2v.size(), 10u);
  for (std::size_t v = 0; v < b.vertices.size(); ++v) EXPECT_LT((b.vertices[v] - t.vertices[v]).norm(), 1e-15) << v;
  EXPECT_EQ(b.t2v, t.t2v);
  EXPECT_EQ(b.e2v, t.e2v);
  EXPECT_EQ(b.edge_refs, t.edge_refs);
  EXPECT_EQ(b.triangle_refs, t.triangle_refs);
  EXPECT_EQ(std::set<int>(b.edge_refs.begin(), b.edge_refs.end()), (std::set<int>{10, 20}));
  EXPECT_EQ(std::set<int>(b.triangle_refs.begin(), b.triangle_refs.end()), (std::set<int>{7}));
}

// FreeFem's own .msh (savemesh(Th, "x.msh"), tests/data/dialects) is the mesh that its savemesh
// .mesh of the same geometry holds: the same vertices, triangles with their regions, and boundary
// edges with their labels.
TEST(FreeFemMsh, ReadsAsTheSameMeshAsItsMeditForm) {
  const std::string dir = std::string(BITEMESH_TEST_DATA) + "/dialects/";
  const Mesh f = read_gmsh(dir + "freefem_two_regions.msh"), m = read_medit_mesh(dir + "freefem_two_regions.mesh");
  EXPECT_EQ(f.vertices.size(), 57u);
  EXPECT_EQ(f.vertices, m.vertices);
  EXPECT_EQ(f.vertex_refs, m.vertex_refs);
  EXPECT_EQ(f.t2v, m.t2v);
  EXPECT_EQ(f.triangle_refs, m.triangle_refs);
  EXPECT_EQ(f.e2v, m.e2v);
  EXPECT_EQ(f.edge_refs, m.edge_refs);
  const TempDir tmp;
  auto error_for = [&](const std::string& text) { return msh_error(tmp, text); };
  EXPECT_NE(error_for("3 1 0\n0 0 1\n1 0 1\n0 1 1\n1 2 4 0\n").find("bad.msh:5: triangle 1 vertex 4 is not a vertex (the mesh has 3"),
            std::string::npos);
  EXPECT_NE(error_for("3 1 1\n0 0 1\n1 0 1\n0 1 1\n1 2 3 0\n").find("unexpected end of file: expected boundary edge 1 vertex"),
            std::string::npos);
  EXPECT_NE(error_for("3 0 0\n0 0 1\n1 0 1\n0 1 1\n7\n").find("more after the 0 boundary edges"), std::string::npos);
}

TEST(GmshFormat, BadBinaryFilesFailClearly) {
  const TempDir dir;
  const std::string good = slurp(std::string(BITEMESH_TEST_DATA) + "/dialects/gmsh_square_bin.msh");
  auto error_for = [&](const std::string& bytes) { return msh_error(dir, bytes); };
  // Cut anywhere inside the sections (byte 40 ends $MeshFormat: a file of no sections): a message
  // naming the file, never a crash or a partial mesh.
  for (std::size_t cut = 41; cut + 20 < good.size(); cut += 11)
    EXPECT_NE(error_for(good.substr(0, cut)).find("bad.msh"), std::string::npos) << cut;
  // A node count the file cannot hold: refused before anything is allocated for it.
  const std::size_t nodes = good.find("$Nodes\n") + 7;
  std::string huge = good;
  const std::uint64_t big = 1ull << 40;
  std::memcpy(&huge[nodes], &big, 8);
  EXPECT_NE(error_for(huge).find("truncated: node block count 1099511627776 needs 20 bytes each"), std::string::npos)
      << error_for(huge);
  // The last node's z and the last triangle's last node (Gmsh writes the triangles' block last):
  // the entity and the byte of the line or word.
  const std::size_t z = good.find("\n$EndNodes") - 8, last_node = good.find("\n$EndElements") - 8;
  std::string lifted = good;
  const double one = 1.0;
  std::memcpy(&lifted[z], &one, 8);
  EXPECT_NE(error_for(lifted).find("has z != 0: not a planar mesh (at byte " + std::to_string(z - 16) + ")"), std::string::npos)
      << error_for(lifted);
  std::string dangling = good;
  const std::uint64_t nowhere = 999999;
  std::memcpy(&dangling[last_node], &nowhere, 8);
  EXPECT_NE(error_for(dangling).find("refers to node 999999, which is not defined (at byte " + std::to_string(last_node) + ")"),
            std::string::npos)
      << error_for(dangling);
  EXPECT_NE(error_for("$MeshFormat\n4.1 1 4\n").find("the data size (size_t) must be 8"), std::string::npos);
  EXPECT_NE(error_for("$MeshFormat\n2.2 1 8\n").find("the binary reader reads MSH 4.1"), std::string::npos);
}

TEST(GmshFormat, BadFiles) {
  const TempDir dir;
  auto error_of_file = [&](const std::string& text) { return msh_error(dir, text); };
  EXPECT_NE(error_of_file("$MeshFormat\n4.1 1 8\n$EndMeshFormat\n").find("the byte-order int is"), std::string::npos);
  EXPECT_NE(error_of_file("$MeshFormat\n3.0 0 8\n$EndMeshFormat\n").find("unsupported .msh version"), std::string::npos);
  EXPECT_NE(error_of_file("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n1\n1 2 2 0 0 1 2 3\n$EndElements\n")
                .find("node 2, which is not defined"),
            std::string::npos);
  EXPECT_NE(error_of_file("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n").find("unexpected end of file"),
            std::string::npos);
  EXPECT_NE(error_of_file("hello").find("expected a $Section"), std::string::npos);
}

TEST(OtherFormats, VtuNodeEleAndDispatch) {
  const TempDir dir;
  const Mesh m = annulus_mesh();
  std::vector<double> q(m.t2v.size(), 0.75);
  write_mesh(m, dir.file("a.vtu"), {{"quality", q}, {"nonconformity", q}});
  const std::string vtu = slurp(dir.file("a.vtu"));
  EXPECT_NE(vtu.find("NumberOfCells=\"" + std::to_string(m.t2v.size()) + "\""), std::string::npos);
  EXPECT_EQ(count(vtu, "Name=\"quality\""), 1u);
  EXPECT_EQ(count(vtu, "<DataArray"), 7u);  // points, 3 cell arrays, ref, 2 fields
  const std::vector<double> one{1.0};
  EXPECT_THROW(write_vtu(m, {{"short", one}}, dir.file("b.vtu")), InvalidInput);
  write_mesh(m, dir.file("a.node"));
  EXPECT_EQ(slurp(dir.file("a.node")).rfind(std::to_string(m.vertices.size()) + " 2 0 1\n", 0), 0u);
  EXPECT_EQ(slurp(dir.file("a.ele")).rfind(std::to_string(m.t2v.size()) + " 3 1\n", 0), 0u);
  write_mesh(m, dir.file("a.mesh"));
  EXPECT_EQ(read_medit_mesh(dir.file("a.mesh")).t2v.size(), m.t2v.size());
  write_mesh(m, dir.file("a.svg"), {{"quality", q}});
  EXPECT_EQ(count(slurp(dir.file("a.svg")), "<polygon"), m.t2v.size());
  EXPECT_THROW(write_mesh(m, dir.file("a.stl")), InvalidInput);
  WriteOptions keep;
  keep.overwrite = false;
  EXPECT_THROW(write_mesh(m, dir.file("a.mesh"), {}, keep), Error);
}

}  // namespace
}  // namespace bitemesh
