// Tests of the writers: Medit .mesh/.sol round trips, atomic writes, the SVG picture.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "bitemesh/core/atomic_file.hpp"
#include "bitemesh/core/cdt.hpp"
#include "bitemesh/core/domain.hpp"
#include "bitemesh/core/medit_io.hpp"
#include "bitemesh/core/svg.hpp"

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
  EXPECT_EQ(a.vertices, b.vertices);  // %.17g round-trips exactly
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

}  // namespace
}  // namespace bitemesh
