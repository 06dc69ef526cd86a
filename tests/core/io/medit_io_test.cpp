// SPDX-License-Identifier: BSD-3-Clause
// Tests of the Medit .mesh / .sol readers and of the domain taken from a mesh boundary.
#include "bitemesh/core/io/medit_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "core/test_util.hpp"

namespace bitemesh {
namespace {

using test::error_of;

Mesh mesh_of(const std::string& text) {
  std::istringstream in(text);
  return parse_medit_mesh(in, "m.mesh");
}

std::vector<Metric> sol_of(const std::string& text, std::size_t nv) {
  std::istringstream in(text);
  return parse_medit_sol(in, "m.sol", nv);
}

// A structured n x n grid of [0,1]^2 split into triangles, as a Medit file, optionally without
// the square [1/3, 2/3]^2 (a hole), and optionally with Edges on the outer boundary.
std::string grid_mesh(int n, bool hole, bool edges) {
  std::ostringstream o;
  o << "MeshVersionFormatted 2\nDimension 2\nVertices\n" << (n + 1) * (n + 1) << "\n";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) o << double(i) / n << " " << double(j) / n << " 0\n";
  std::vector<std::array<int, 3>> tris;
  auto id = [&](int i, int j) { return j * (n + 1) + i + 1; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (hole && i >= n / 3 && i < 2 * n / 3 && j >= n / 3 && j < 2 * n / 3) continue;
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  if (edges) {
    o << "Edges\n" << 4 * n << "\n";
    for (int i = 0; i < n; ++i) o << id(i, 0) << " " << id(i + 1, 0) << " 1\n";
    for (int j = 0; j < n; ++j) o << id(n, j) << " " << id(n, j + 1) << " 2\n";
    for (int i = n; i > 0; --i) o << id(i, n) << " " << id(i - 1, n) << " 3\n";
    for (int j = n; j > 0; --j) o << id(0, j) << " " << id(0, j - 1) << " 4\n";
  }
  o << "Triangles\n" << tris.size() << "\n";
  for (const auto& t : tris) o << t[0] << " " << t[1] << " " << t[2] << " 7\n";
  o << "Corners\n4\n" << id(0, 0) << " " << id(n, 0) << " " << id(n, n) << " " << id(0, n) << "\nEnd\n";
  return o.str();
}

TEST(MeditMesh, ReadsAGrid) {
  const Mesh m = mesh_of(grid_mesh(6, false, true));
  EXPECT_EQ(m.vertices.size(), 49u);
  EXPECT_EQ(m.t2v.size(), 72u);
  EXPECT_EQ(m.e2v.size(), 24u);
  EXPECT_EQ(m.edge_refs[6], 2);
  EXPECT_EQ(m.triangle_refs[0], 7);
  EXPECT_EQ(m.corners.size(), 4u);
  EXPECT_LT((m.vertices[9] - Vec2(2.0 / 6, 1.0 / 6)).norm(), 1e-6);  // written with 6 digits
}

TEST(MeditMesh, TokensMaySpreadOverLinesWithComments) {
  const Mesh m = mesh_of("MeshVersionFormatted 2 # a comment\nDimension\n3\nVertices 3\n0 0 0 1 1 0 0 1\n0 1 0 1\n"
                         "Triangles 1 1 2 3 0\nEnd\n");
  EXPECT_EQ(m.vertices.size(), 3u);
  EXPECT_EQ(m.t2v.size(), 1u);
}

TEST(MeditMesh, MalformedFiles) {
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 2\n0 0 1\n"); }).find("unexpected end of file"), std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Dimension 4\n"); }).find("m.mesh:1: dimension must be 2"), std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 1\n0 zero 1\n"); }).find("m.mesh:3: vertex 1 y 'zero' is not a number"),
            std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 2\n0 0 0\n1 0 0\nEdges 1\n1 3 0\n"); }).find("m.mesh:6: edge 1 vertex 3 is not a vertex"),
            std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nTriangles 1\n1 2 3 0\n"); }).find("before Vertices"), std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Vertices 1\n0 0 0\n"); }).find("before Dimension"), std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 1\n0 0 0\nHexahedra 1\n"); }).find("unknown or unsupported keyword 'hexahedra'"),
            std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 3000000000\n"); }).find("out of range"), std::string::npos);
  // A huge but accepted count is not allocated up front: the error comes at the end of the data.
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 2000000000\n0 0 0\n"); }).find("unexpected end of file"), std::string::npos);
  EXPECT_NE(error_of([] { mesh_of("Dimension 3\nVertices 1\n0 0 1 0\n"); }).find("not a planar mesh"), std::string::npos);
}

// --- files written by other tools (tests/data/dialects/README.md says how each was made) ---------

std::string dialect(const std::string& file) { return std::string(BITEMESH_TEST_DATA) + "/dialects/" + file; }

std::map<int, int> ref_counts(const std::vector<int>& refs) {
  std::map<int, int> c;
  for (const int r : refs) ++c[r];
  return c;
}

TEST(MeditDialects, FreeFemSavemeshIsRead) {
  // BAMG's dialect: quoted Identifier and Geometry strings before Vertices, and its geometry maps
  // after Triangles. The counts and references are those the file declares (counted with awk).
  const Mesh m = read_medit_mesh(dialect("freefem_two_regions.mesh"));
  EXPECT_EQ(m.vertices.size(), 57u);
  EXPECT_EQ(m.e2v.size(), 32u);
  EXPECT_EQ(m.t2v.size(), 92u);
  EXPECT_EQ(ref_counts(m.triangle_refs), (std::map<int, int>{{0, 26}, {1, 66}}));
  EXPECT_EQ(ref_counts(m.edge_refs), (std::map<int, int>{{1, 5}, {2, 5}, {3, 5}, {4, 5}, {5, 12}}));
}

TEST(MeditDialects, FfbamgOutputIsRead) {
  // ffbamg adds the support maps (a quoted MeshSupportOfVertices, VertexOnSupportTriangle, ...).
  const Mesh m = read_medit_mesh(dialect("ffbamg_adapted.mesh"));
  EXPECT_EQ(m.vertices.size(), 42u);
  EXPECT_EQ(m.e2v.size(), 32u);
  EXPECT_EQ(m.t2v.size(), 62u);
  EXPECT_EQ(ref_counts(m.triangle_refs), (std::map<int, int>{{0, 14}, {1, 48}}));
  EXPECT_EQ(m.vertices[0], Vec2(0, 1));  // the file's first vertex, "0 1 17"
  EXPECT_EQ(m.vertex_refs[0], 17);
}

TEST(MeditDialects, GmshMeditOutputIsRead) {
  const Mesh m = read_medit_mesh(dialect("gmsh_square.mesh"));  // Dimension 3, every z = 0
  EXPECT_EQ(m.vertices.size(), 20u);
  EXPECT_EQ(m.e2v.size(), 12u);
  EXPECT_EQ(m.t2v.size(), 26u);
  EXPECT_EQ(m.vertices[2], Vec2(1, 1));
}

TEST(MeditDialects, MmgKeywordsAreReadOrSkippedByTheirLayout) {
  const Mesh m = read_medit_mesh(dialect("mmg_keywords.mesh"));
  EXPECT_EQ(m.vertices.size(), 5u);
  EXPECT_EQ(m.t2v.size(), 4u);
  EXPECT_EQ(m.corners, (std::vector<std::uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.required_vertices, (std::vector<std::uint32_t>{4}));
  EXPECT_EQ(m.required_edges, (std::vector<std::uint32_t>{0, 2}));  // "RequiredEdges 2 1 3"
  const Domain d = domain_from_mesh_boundary(m);
  EXPECT_EQ(d.required_segments, (std::vector<std::uint8_t>{1, 0, 1, 0}));  // segment e is edge e
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 2\n0 0 0\n1 0 0\nEdges 1\n1 2 0\nRequiredEdges 1\n2\n"); })
                .find("m.mesh:8: RequiredEdges entry 1: 2 is not an edge (the mesh has 1 edges before it"),
            std::string::npos);
  // A keyword read by the wrong layout would misread what follows: End must come out right after.
  const std::string tail = "Dimension 2\nVertices 2\n0 0 0\n1 0 0\nNormals 1\n0 1\nTangents 1\n1 0\nVertexOnSupportEdge 1\n1 1 0.5\n"
                           "Identifier\n\"a # not a comment\"\nEnd\n";
  EXPECT_EQ(mesh_of(tail).vertices.size(), 2u);
  // One value too few in a 3-value layout: the next keyword is read as the missing real.
  EXPECT_NE(error_of([] { mesh_of("Dimension 2\nVertices 1\n0 0 0\nVertexOnGeometricEdge 1\n1 1\nEnd\n"); })
                .find("m.mesh:6: vertexongeometricedge entry 1 'End' is not a number"),
            std::string::npos);
}

TEST(MeditDialects, StringsAndUnknownKeywordsFailClearly) {
  const std::string unterminated = error_of([] { mesh_of("MeshVersionFormatted 1\nDimension 2\nIdentifier\n\"no end\nVertices 0\n"); });
  EXPECT_NE(unterminated.find("m.mesh:4: identifier must be followed by a quoted string, not '\"no end'"), std::string::npos)
      << unterminated;
  const std::string bare = error_of([] { mesh_of("Dimension 2\nGeometry\nfile.geo\n"); });
  EXPECT_NE(bare.find("m.mesh:3: geometry must be followed by a quoted string"), std::string::npos) << bare;
  const std::string unknown = error_of([] { mesh_of("Dimension 2\nVertices 1\n0 0 0\nCrackedEdges 1\n1 2 3 4\n"); });
  EXPECT_NE(unknown.find("m.mesh:4: unknown or unsupported keyword 'crackededges' (its layout is unknown"), std::string::npos)
      << unknown;
}

TEST(MeditMesh, ReadsPastItsBufferWithTheRightLines) {
  // More than the reader's 1 MiB buffer: tokens cut by a refill are whole, and lines still count.
  const int n = 120000;
  std::ostringstream o;
  o << std::setprecision(17) << "MeshVersionFormatted 2\nDimension 2\nVertices\n" << n << "\n";
  for (int i = 0; i < n; ++i) o << 0.001 * i << " " << 0.5 + 1e-7 * i << " " << i % 7 << "\n";
  o << "Triangles\n1\n1 2 x 0\n";
  std::istringstream in(o.str());
  ASSERT_GT(o.str().size(), std::size_t{2} << 20);
  const std::string e = error_of([&] { parse_medit_mesh(in, "big.mesh"); });
  EXPECT_NE(e.find("big.mesh:" + std::to_string(n + 7) + ": triangle 1 vertex 'x' is not an integer"), std::string::npos) << e;
  std::istringstream ok(o.str().substr(0, o.str().rfind("Triangles")));
  const Mesh m = parse_medit_mesh(ok, "big.mesh");
  ASSERT_EQ(m.vertices.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(m.vertices[n - 1], Vec2(0.001 * (n - 1), 0.5 + 1e-7 * (n - 1)));
  EXPECT_EQ(m.vertex_refs[n - 1], (n - 1) % 7);
  // A token longer than the buffer is refused, not grown into.
  std::istringstream huge("Dimension 2\nVertices 1\n" + std::string((1 << 20) + 10, '7') + " 0 0\n");
  EXPECT_NE(error_of([&] { parse_medit_mesh(huge, "huge.mesh"); }).find("huge.mesh:3: a token longer than 1048576 bytes"),
            std::string::npos);
}

TEST(MeditSol, TensorAndScalar) {
  const auto t = sol_of("MeshVersionFormatted 2\nDimension 2\nSolAtVertices\n2\n1 3\n100 0 1\n4 1 2\nEnd\n", 2);
  Metric want;
  want << 4, 1, 1, 2;
  EXPECT_EQ(t[1], want);
  const auto s = sol_of("Dimension 2\nSolAtVertices 2 1 1\n0.5\n0.25\n", 2);
  EXPECT_EQ(s[1], metric_isotropic(0.25));
}

TEST(MeditSol, Errors) {
  const std::string wrong_count = error_of([] { sol_of("Dimension 2\nSolAtVertices\n3\n1 1\n1\n1\n1\n", 2); });
  EXPECT_NE(wrong_count.find("m.sol:3: has 3 values but the mesh has 2 vertices"), std::string::npos) << wrong_count;
  const std::string bad = error_of([] { sol_of("Dimension 2\nSolAtVertices 2 1 3\n1 0 1\n1 2 1\n", 2); });
  EXPECT_NE(bad.find("m.sol:4: vertex 2: not a metric: not positive definite"), std::string::npos) << bad;
  EXPECT_THROW(sol_of("Dimension 2\nSolAtVertices 1 1 1\n-1\n", 1), InvalidMetric);
  EXPECT_THROW(sol_of("Dimension 2\nSolAtVertices 1 1 3\n1 0 nan\n", 1), InvalidInput);
  EXPECT_NE(error_of([] { sol_of("Dimension 2\nSolAtVertices 1 1 2\n1 0\n", 1); }).find("vector solution"), std::string::npos);
  EXPECT_NE(error_of([] { sol_of("Dimension 2\nSolAtVertices 1 1 5\n1\n", 1); }).find("m.sol:2: unknown solution type 5 (1 to 4 are)"),
            std::string::npos);
  EXPECT_NE(error_of([] { sol_of("Dimension 2\nSolAtVertices 1 0\n", 1); }).find("the number of solutions must be 1 to 64, not 0"),
            std::string::npos);
  EXPECT_NE(error_of([] { sol_of("Dimension 2\nSolAtVertices 2 1 1\n1\n", 2); }).find("unexpected end of file"), std::string::npos);
}


// The reader keeps one line per vertex only once the file stops giving a vertex a line; a message
// must name the right line either way: a regular file, a comment between vertices, two vertices on
// one line, and a vertex split over two lines.
TEST(MeditSol, ErrorsNameTheVertexsLineInAnyLayout) {
  const auto line_of_error = [](const std::string& values) {
    return error_of([&] { sol_of("Dimension 2\nSolAtVertices 4 1 3\n" + values, 4); });
  };
  const std::string regular = line_of_error("1 0 1\n1 0 1\n1 0 1\n1 2 1\n");
  EXPECT_NE(regular.find("m.sol:6: vertex 4: not a metric"), std::string::npos) << regular;
  const std::string commented = line_of_error("1 0 1\n# a comment\n1 0 1\n1 0 1\n1 2 1\n");
  EXPECT_NE(commented.find("m.sol:7: vertex 4: not a metric"), std::string::npos) << commented;
  const std::string bad_before_the_comment = line_of_error("1 0 1\n1 2 1\n# a comment\n1 0 1\n1 0 1\n");
  EXPECT_NE(bad_before_the_comment.find("m.sol:4: vertex 2: not a metric"), std::string::npos) << bad_before_the_comment;
  const std::string two_on_a_line = line_of_error("1 0 1 1 0 1\n1 0 1\n1 2 1\n");
  EXPECT_NE(two_on_a_line.find("m.sol:5: vertex 4: not a metric"), std::string::npos) << two_on_a_line;
  const std::string split = line_of_error("1 0 1\n1 0\n1\n1 2 1\n1 0 1\n");
  EXPECT_NE(split.find("m.sol:6: vertex 3: not a metric"), std::string::npos) << split;
}
// A SolAtVertices with several solutions (as FreeFem's savesol writes a field beside its metric):
// each vertex's line holds them in the order of the types line.
constexpr const char* kThreeSolutions =
    "MeshVersionFormatted 2\nDimension 2\nSolAtVertices\n2\n3 1 2 3\n"
    "0.5 7 8 100 1 4\n"   // vertex 1: u = 0.5, v = (7, 8), M = [100 1; 1 4]
    "0.25 9 10 9 2 1\n"   // vertex 2: u = 0.25, v = (9, 10), M = [9 2; 2 1]
    "End\n";

TEST(MeditSol, SeveralSolutionsThePickedOneIsRead) {
  // The metric: the only tensor, found without an index, and the same when asked for by position.
  for (const int index : {0, 3}) {
    std::istringstream in(kThreeSolutions);
    const auto m = parse_medit_sol(in, "f.sol", 2, index);
    Metric want;
    want << 9, 2, 2, 1;
    EXPECT_EQ(m[1], want) << index;
  }
  // The scalar field: the only type 1 (the Hessian's input), or a size picked by position.
  std::istringstream in(kThreeSolutions);
  const SolValues u = parse_medit_sol_values(in, "f.sol", 2, {SolSelect::Want::kScalar, 0});
  EXPECT_EQ(u.type, 1);
  EXPECT_EQ(u.values, (std::vector<double>{0.5, 0.25}));
  std::istringstream in1(kThreeSolutions);
  EXPECT_EQ(parse_medit_sol(in1, "f.sol", 2, 1)[1], metric_isotropic(0.25));
}

TEST(MeditSol, SeveralSolutionsRefuseWhatCannotBePicked) {
  const auto fails = [](const std::string& text, int index, SolSelect::Want want) {
    return error_of([&] {
      std::istringstream in(text);
      parse_medit_sol_values(in, "f.sol", 2, {want, index});
    });
  };
  const auto kMetric = SolSelect::Want::kMetric, kScalar = SolSelect::Want::kScalar;
  EXPECT_NE(fails(kThreeSolutions, 2, kMetric).find("f.sol:5: solution 2 has type 2, not a size (type 1) or a metric tensor (type 3)"),
            std::string::npos);
  EXPECT_NE(fails(kThreeSolutions, 3, kScalar).find("solution 3 has type 3, not a scalar (type 1)"), std::string::npos);
  EXPECT_NE(fails(kThreeSolutions, 4, kMetric).find("solution 4 was asked for, but the file has 3"), std::string::npos);
  const std::string two_tensors = "Dimension 2\nSolAtVertices 2 2 3 3\n1 0 1 1 0 1\n1 0 1 1 0 1\n";
  EXPECT_NE(fails(two_tensors, 0, kMetric).find("holds 2 solutions of types 3, 3, 2 of type 3: pick one by its position"),
            std::string::npos);
  EXPECT_NE(fails(two_tensors, 0, kScalar).find("holds solutions of types 3, 3, none of them a scalar (type 1)"), std::string::npos);
  EXPECT_NE(fails("Dimension 2\nSolAtVertices 2 2 1 1\n1 1\n1 1\n", 0, kScalar).find("2 of type 1: pick one"), std::string::npos);
  // Truncated inside the second vertex's line of several solutions.
  EXPECT_NE(fails("Dimension 2\nSolAtVertices 2 2 1 3\n1 1 0 1\n1 1\n", 0, kMetric).find("unexpected end of file: expected a value of vertex 2"),
            std::string::npos);
}

TEST(MeshBoundary, SubdomainsBecomeInternalSegmentsAndRegions) {
  // A 6 x 6 grid whose left half has reference 3 and right half 5 (mmg's multi-material input):
  // the 6 edges on x = 1/2 become segments (reference 0), and each half a region point, inside it,
  // with its reference. With the outer boundary given as Edges, the interface is added the same.
  for (const bool edges : {false, true}) {
    Mesh m = mesh_of(grid_mesh(6, false, edges));
    for (std::size_t t = 0; t < m.t2v.size(); ++t) {
      const auto& v = m.t2v[t];
      m.triangle_refs[t] = (m.vertices[v[0]] + m.vertices[v[1]] + m.vertices[v[2]]).x() / 3 < 0.5 ? 3 : 5;
    }
    const Domain d = domain_from_mesh_boundary(m);
    std::size_t interface = 0;
    for (std::size_t s = 0; s < d.segments.size(); ++s) {
      const Vec2 &a = d.vertices[d.segments[s][0]], &b = d.vertices[d.segments[s][1]];
      if (std::abs(a.x() - 0.5) < 1e-12 && std::abs(b.x() - 0.5) < 1e-12) {
        ++interface;
        EXPECT_EQ(d.segment_markers[s], 0);
      }
    }
    EXPECT_EQ(interface, 6u);
    EXPECT_EQ(d.segments.size(), 24u + 6u);
    ASSERT_EQ(d.regions.size(), 2u);
    for (const Domain::Region& r : d.regions) {
      EXPECT_EQ(r.tag, r.point.x() < 0.5 ? 3 : 5);
      EXPECT_GT(std::min(std::abs(r.point.x() - 0.5), std::min(r.point.x(), 1 - r.point.x())), 0.01);
    }
    EXPECT_TRUE(d.holes.empty());
  }
  // One reference: no interface, one region, with that reference.
  const Domain one = domain_from_mesh_boundary(mesh_of(grid_mesh(6, true, false)));
  ASSERT_EQ(one.regions.size(), 1u);
  EXPECT_EQ(one.regions[0].tag, 7);
  EXPECT_EQ(one.holes.size(), 1u);
}

TEST(MeshBoundary, FromEdgesKeepsReferencesAndCorners) {
  const Domain d = domain_from_mesh_boundary(mesh_of(grid_mesh(6, false, true)));
  EXPECT_EQ(d.segments.size(), 24u);
  EXPECT_EQ(d.vertices.size(), 24u);  // interior vertices are dropped
  EXPECT_EQ(d.segment_markers[23], 4);
  EXPECT_EQ(d.required_vertices.size(), 4u);
  EXPECT_TRUE(d.holes.empty());
  EXPECT_NO_THROW(validate_domain(d));
}

TEST(MeshBoundary, FromTrianglesFindsTheHole) {
  const Domain d = domain_from_mesh_boundary(mesh_of(grid_mesh(9, true, false)));
  EXPECT_EQ(d.segments.size(), 36u + 12u);
  ASSERT_EQ(d.holes.size(), 1u);
  EXPECT_GT(d.holes[0].x(), 1.0 / 3 - 1e-3);
  EXPECT_LT(d.holes[0].x(), 2.0 / 3 + 1e-3);
  EXPECT_NO_THROW(validate_domain(d));
  // Deep inside the hole, not just across one of its edges: curve resampling moves the hole's
  // boundary by up to the Hausdorff tolerance, and a seed within that of the loop was lost to it
  // (which made resample_curves refuse the whole domain). The hole is [1/3, 2/3]^2: its centre is
  // 1/6 from the loop, as is the point half-way across from the middle edge of a side.
  const Vec2 h = d.holes[0];
  const double depth = std::min({h.x() - 1.0 / 3, 2.0 / 3 - h.x(), h.y() - 1.0 / 3, 2.0 / 3 - h.y()});
  EXPECT_GT(depth, 1.0 / 6 - 1e-9);
}

}  // namespace
}  // namespace bitemesh

namespace bitemesh {
namespace {

// --- binary Medit (.meshb, .solb) ---------------------------------------------------------------

struct BinaryFile {
  std::string path;
  explicit BinaryFile(const std::string& name) : path((std::filesystem::temp_directory_path() / name).string()) {}
  ~BinaryFile() { std::filesystem::remove(path); }
  void write(const std::vector<unsigned char>& bytes) const {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
};

// Little-endian words, as the format's specification lays a file out (the test's own encoder).
struct Bytes {
  std::vector<unsigned char> b;
  bool big = false;
  void word(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<unsigned char>(v >> (8 * (big ? n - 1 - i : i))));
  }
  void i32(std::int64_t v) { word(static_cast<std::uint32_t>(static_cast<std::int32_t>(v)), 4); }
  void f64(double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, 8);
    word(u, 8);
  }
};

// A version 2 file by hand: Dimension 2, three vertices, an unknown Normals record (code 60)
// that the reader must skip by its offset, one triangle, End.
Bytes hand_built_meshb(bool big_endian) {
  Bytes f;
  f.big = big_endian;
  f.i32(1), f.i32(2);
  f.i32(3), f.i32(20), f.i32(2);  // Dimension: the next record at byte 20
  f.i32(4), f.i32(20 + 12 + 3 * 20), f.i32(3);  // Vertices: 3 lines of x y (doubles) and a reference
  const double xy[3][2] = {{0, 0}, {1, 0}, {0.25, 0.75}};
  for (int k = 0; k < 3; ++k) f.f64(xy[k][0]), f.f64(xy[k][1]), f.i32(10 + k);
  f.i32(60), f.i32(92 + 12 + 16), f.i32(1), f.f64(0), f.f64(1);  // Normals: skipped
  f.i32(6), f.i32(120 + 12 + 16), f.i32(1), f.i32(1), f.i32(2), f.i32(3), f.i32(7);  // Triangles
  f.i32(54), f.i32(0);  // End
  return f;
}

TEST(Meshb, HandBuiltFileInEitherByteOrder) {
  for (const bool big : {false, true}) {
    const BinaryFile file(big ? "bitemesh_hand_be.meshb" : "bitemesh_hand_le.meshb");
    const Bytes bytes = hand_built_meshb(big);
    ASSERT_EQ(bytes.b.size(), 156u);
    file.write(bytes.b);
    const Mesh m = read_medit_mesh(file.path);  // dispatched by the extension
    ASSERT_EQ(m.vertices.size(), 3u);
    EXPECT_EQ(m.vertices[2], Vec2(0.25, 0.75));
    EXPECT_EQ(m.vertex_refs, (std::vector<int>{10, 11, 12}));
    ASSERT_EQ(m.t2v.size(), 1u);
    EXPECT_EQ(m.t2v[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(m.triangle_refs[0], 7);
  }
}

TEST(Meshb, EveryVersionRoundTrips) {
  Mesh a = mesh_of(grid_mesh(5, true, true));
  for (std::size_t v = 0; v < a.vertices.size(); ++v) a.vertices[v] += Vec2(1e-9, -3e-10) * static_cast<double>(v);  // bits to keep
  a.required_vertices = {3, 9};
  a.required_edges = {1, 4};
  for (const int version : {1, 2, 3, 4}) {
    SCOPED_TRACE(version);
    const BinaryFile file("bitemesh_round.meshb");
    write_meshb(a, file.path, version);
    const Mesh b = read_meshb(file.path);
    ASSERT_EQ(b.vertices.size(), a.vertices.size());
    // 32-bit reals in version 1, the same bits otherwise.
    auto stored = [&](double x) { return version == 1 ? static_cast<double>(static_cast<float>(x)) : x; };
    for (std::size_t v = 0; v < a.vertices.size(); ++v) {
      ASSERT_EQ(b.vertices[v].x(), stored(a.vertices[v].x())) << "vertex " << v;
      ASSERT_EQ(b.vertices[v].y(), stored(a.vertices[v].y())) << "vertex " << v;
    }
    EXPECT_EQ(b.t2v, a.t2v);
    EXPECT_EQ(b.e2v, a.e2v);
    EXPECT_EQ(b.edge_refs, a.edge_refs);
    EXPECT_EQ(b.triangle_refs, a.triangle_refs);
    EXPECT_EQ(b.corners, a.corners);
    EXPECT_EQ(b.required_vertices, a.required_vertices);
    EXPECT_EQ(b.required_edges, a.required_edges);
    const std::size_t int_bytes = version == 4 ? 8 : 4, real_bytes = version == 1 ? 4 : 8, off = version >= 3 ? 8 : 4;
    const std::size_t records = 7;  // Dimension, Vertices, Edges, Triangles, Corners, RequiredVertices, RequiredEdges
    const std::size_t expect = 8 + (records + 1) * (4 + off) + 4 + (records - 1) * int_bytes +
                               a.vertices.size() * (2 * real_bytes + int_bytes) + a.e2v.size() * 3 * int_bytes +
                               a.t2v.size() * 4 * int_bytes +
                               (a.corners.size() + a.required_vertices.size() + a.required_edges.size()) * int_bytes;
    EXPECT_EQ(std::filesystem::file_size(file.path), expect);
  }
  // .solb: tensors and back, through read_medit_sol's dispatch.
  std::vector<Metric> metrics;
  for (const Vec2& p : a.vertices) metrics.push_back(metric_from_radii(0.1 + p.x(), 0.01 + 0.1 * p.y(), 2.0 * p.x()));
  const BinaryFile sol("bitemesh_round.solb");
  write_solb(metrics, sol.path);
  EXPECT_EQ(read_medit_sol(sol.path, metrics.size()), metrics);
  EXPECT_NE(error_of([&] { read_medit_sol(sol.path, metrics.size() + 1); }).find("values but the mesh has"), std::string::npos);
}

// A version 2 .solb by hand with three solutions (types 1, 2, 3), the values of kThreeSolutions.
TEST(Meshb, SolbWithSeveralSolutions) {
  Bytes f;
  f.i32(1), f.i32(2);
  f.i32(3), f.i32(20), f.i32(2);
  f.i32(62), f.i32(20 + 28 + 2 * 6 * 8), f.i32(2), f.i32(3), f.i32(1), f.i32(2), f.i32(3);
  for (const double x : {0.5, 7.0, 8.0, 100.0, 1.0, 4.0, 0.25, 9.0, 10.0, 9.0, 2.0, 1.0}) f.f64(x);
  f.i32(54), f.i32(0);
  const BinaryFile file("bitemesh_three.solb");
  file.write(f.b);
  Metric want;
  want << 9, 2, 2, 1;
  EXPECT_EQ(read_medit_sol(file.path, 2)[1], want);
  EXPECT_EQ(read_medit_sol_values(file.path, 2, {SolSelect::Want::kScalar, 0}).values, (std::vector<double>{0.5, 0.25}));
  EXPECT_NE(error_of([&] { read_medit_sol(file.path, 2, 2); }).find("solution 2 has type 2"), std::string::npos);
  // Two vertices declared, one vertex's values present: refused before reading.
  f.b.resize(20 + 28 + 6 * 8);
  file.write(f.b);
  EXPECT_NE(error_of([&] { read_medit_sol(file.path, 2); }).find("truncated: SolAtVertices declares 2 vertices"), std::string::npos);
}

TEST(Meshb, MalformedFilesFailClearly) {
  const BinaryFile file("bitemesh_bad.meshb");
  auto error_for = [&](const std::vector<unsigned char>& bytes) {
    file.write(bytes);
    return error_of([&] { read_meshb(file.path); });
  };
  const std::vector<unsigned char> good = hand_built_meshb(false).b;
  // Truncated anywhere: a message, never a crash.
  for (std::size_t cut = 0; cut < good.size(); cut += 7) {
    const std::string e = error_for({good.begin(), good.begin() + static_cast<std::ptrdiff_t>(cut)});
    EXPECT_NE(e.find("bitemesh_bad.meshb"), std::string::npos) << cut;
    EXPECT_FALSE(e.empty()) << cut;
  }
  Bytes text;
  text.b = {'M', 'e', 's', 'h', 'V', 'e', 'r', 's'};
  EXPECT_NE(error_for(text.b).find("not a binary Medit file"), std::string::npos);
  Bytes v5;
  v5.i32(1), v5.i32(5);
  EXPECT_NE(error_for(v5.b).find("unsupported binary Medit version 5"), std::string::npos);
  // A count the file cannot hold is refused before anything is allocated for it.
  Bytes huge;
  huge.i32(1), huge.i32(2), huge.i32(3), huge.i32(20), huge.i32(2), huge.i32(4), huge.i32(0), huge.i32(2000000000);
  const std::string e = error_for(huge.b);
  EXPECT_NE(e.find("truncated: Vertices declares 2000000000 lines of 20 bytes, the file has 0 left"), std::string::npos) << e;
  // An unknown record whose offset goes backwards.
  Bytes back;
  back.i32(1), back.i32(2), back.i32(3), back.i32(20), back.i32(2), back.i32(60), back.i32(4);
  EXPECT_NE(error_for(back.b).find("its next-record offset 4 is not after it"), std::string::npos);
  // A bad line names its entity and the byte where it starts (or its bad word), in either byte
  // order: the hand-built file's vertex 2 starts at byte 32 + 20 = 52, its triangle at byte 132.
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big);
    auto with = [&](std::size_t at, auto put) {
      Bytes patch;
      patch.big = big;
      put(patch);
      std::vector<unsigned char> bytes = hand_built_meshb(big).b;
      std::copy(patch.b.begin(), patch.b.end(), bytes.begin() + static_cast<std::ptrdiff_t>(at));
      return error_for(bytes);
    };
    const std::string nan = with(52, [](Bytes& b) { b.f64(std::numeric_limits<double>::quiet_NaN()); });
    EXPECT_NE(nan.find("vertex 2 is not finite (at byte 52)"), std::string::npos) << nan;
    const std::string index = with(136, [](Bytes& b) { b.i32(0); });  // the triangle's second vertex
    EXPECT_NE(index.find("triangle vertex 0 is not a vertex (the mesh has 3 vertices, numbered from 1) (at byte 136)"),
              std::string::npos)
        << index;
    const std::string high = with(140, [](Bytes& b) { b.i32(4); });
    EXPECT_NE(high.find("triangle vertex 4 is not a vertex"), std::string::npos) << high;
  }
}

// .solb in every version and in the other byte order: the values' bits (float32 in version 1).
TEST(Meshb, SolbInEveryVersionAndByteOrder) {
  std::vector<Metric> metrics;
  for (int k = 0; k < 5; ++k) metrics.push_back(metric_from_radii(0.1 + 0.01 * k, 0.003 * (k + 1), 0.7 * k));
  for (const int version : {1, 2, 3, 4}) {
    SCOPED_TRACE(version);
    const BinaryFile file("bitemesh_versions.solb");
    write_solb(metrics, file.path, version);
    const std::vector<Metric> back = read_medit_sol(file.path, metrics.size());
    ASSERT_EQ(back.size(), metrics.size());
    for (std::size_t k = 0; k < metrics.size(); ++k)
      for (const auto& [i, j] : {std::pair{0, 0}, std::pair{0, 1}, std::pair{1, 1}}) {
        const double x = metrics[k](i, j);
        EXPECT_EQ(back[k](i, j), version == 1 ? static_cast<double>(static_cast<float>(x)) : x) << k;
      }
  }
  // Version 2 by hand, big-endian: two sizes.
  Bytes f;
  f.big = true;
  f.i32(1), f.i32(2);
  f.i32(3), f.i32(20), f.i32(2);
  f.i32(62), f.i32(20 + 20 + 16), f.i32(2), f.i32(1), f.i32(1), f.f64(0.5), f.f64(0.25);
  f.i32(54), f.i32(0);
  const BinaryFile file("bitemesh_be.solb");
  file.write(f.b);
  EXPECT_EQ(read_medit_sol_values(file.path, 2, {SolSelect::Want::kScalar, 0}).values, (std::vector<double>{0.5, 0.25}));
}

TEST(MeditSol, EverySolutionReadAsItIsAndWrittenBackInBothForms) {
  // Want::kAll (a transfer's input): the three solutions of kThreeSolutions (types 1, 2, 3), each
  // vertex's six values in the file's order.
  std::istringstream in(kThreeSolutions);
  const SolValues all = parse_medit_sol_values(in, "f.sol", 2, {SolSelect::Want::kAll, 0});
  EXPECT_EQ(all.types, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(all.width(), 6u);
  EXPECT_EQ(all.vertices, 2u);
  ASSERT_EQ(all.values.size(), 12u);
  EXPECT_EQ(std::vector<double>(all.values.begin() + 6, all.values.end()), (std::vector<double>{0.25, 9, 10, 9, 2, 1}));
  std::istringstream in1(kThreeSolutions);
  EXPECT_NE(error_of([&] { parse_medit_sol_values(in1, "f.sol", 2, {SolSelect::Want::kAll, 2}); }).find("no solution index applies"),
            std::string::npos);
  // Written and read back, text and binary, every version: the same bits (version 1: as floats).
  SolValues odd = all;
  odd.values = {0.1, -1e-30, 3.0 / 7.0, 1e30, std::nextafter(1.0, 2.0), -0.0, 1e-40, 2.5, 1.0 / 3.0, 7, 8, 9};
  for (const char* ext : {".sol", ".solb"})
    for (const int version : {1, 2, 3, 4}) {
      if (std::string(ext) == ".sol" && version > 2) continue;
      SCOPED_TRACE(std::string(ext) + " " + std::to_string(version));
      const BinaryFile file(std::string("bitemesh_all") + ext);
      write_medit_sol_values(odd, file.path, true, version);
      const SolValues back = read_medit_sol_values(file.path, 2, {SolSelect::Want::kAll, 0});
      EXPECT_EQ(back.types, odd.types);
      ASSERT_EQ(back.values.size(), odd.values.size());
      for (std::size_t i = 0; i < odd.values.size(); ++i) {
        // Version 1 keeps floats: the binary form their bits, the text form their shortest digits.
        if (version == 1)
          EXPECT_EQ(std::bit_cast<std::uint32_t>(static_cast<float>(back.values[i])),
                    std::bit_cast<std::uint32_t>(static_cast<float>(odd.values[i]))) << i;
        else
          EXPECT_EQ(std::bit_cast<std::uint64_t>(back.values[i]), std::bit_cast<std::uint64_t>(odd.values[i])) << i;
      }
    }
  // A writer checks the values against the types before it writes.
  SolValues bad = all;
  bad.values.pop_back();
  const BinaryFile file("bitemesh_bad.sol");
  EXPECT_NE(error_of([&] { write_medit_sol_values(bad, file.path); }).find("11 values for 2 vertices of 6 each"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(file.path));
  bad = all;
  bad.types = {1, 5};
  EXPECT_NE(error_of([&] { write_medit_sol_values(bad, file.path + "b"); }).find("unknown solution type 5"), std::string::npos);
}

}  // namespace
}  // namespace bitemesh
