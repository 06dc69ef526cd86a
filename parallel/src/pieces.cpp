// SPDX-License-Identifier: BSD-3-Clause
// The partitioned output's manifest and merge (bitemesh/parallel/partitioned.hpp).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/inputs.hpp"
#include "bitemesh/parallel/partitioned.hpp"

namespace bitemesh::parallel {
namespace {

using json = nlohmann::ordered_json;

// Local index of global vertex g in a piece, or -1.
std::int64_t local_of(const PieceSummary& p, std::uint64_t g) {
  if (g >= p.first_vertex && g - p.first_vertex < p.own_vertices) return static_cast<std::int64_t>(g - p.first_vertex);
  const auto it = std::lower_bound(p.other_vertices.begin(), p.other_vertices.end(), g);
  if (it == p.other_vertices.end() || *it != g) return -1;
  return static_cast<std::int64_t>(p.own_vertices + static_cast<std::uint64_t>(it - p.other_vertices.begin()));
}

// The piece whose own range holds g (ids at or above the protection's), or -1.
int range_owner(const std::vector<PieceSummary>& pieces, std::uint64_t g) {
  for (const PieceSummary& p : pieces)
    if (g >= p.first_vertex && g - p.first_vertex < p.own_vertices) return p.rank;
  return -1;
}

// Every piece in rank order assembled into the mesh of the whole: the one a single process makes.
Mesh assemble(const std::vector<PieceSummary>& summaries, std::vector<Mesh>& meshes, std::uint64_t vertices, std::uint64_t triangles,
              const std::string& where) {
  auto fail = [&](const std::string& what) { throw InvalidInput(what, {where, 0, ""}); };
  std::uint64_t held = 0;  // the count is not trusted for allocation: every vertex is in some piece
  for (const Mesh& m : meshes) held += m.vertices.size();
  if (vertices > held) fail("the manifest says " + std::to_string(vertices) + " vertices; its pieces hold " + std::to_string(held));
  Mesh whole;
  whole.vertices.resize(vertices);
  whole.vertex_refs.assign(vertices, 0);
  std::vector<std::uint8_t> seen(vertices, 0);
  for (std::size_t r = 0; r < meshes.size(); ++r) {
    const PieceSummary& s = summaries[r];
    Mesh& m = meshes[r];
    const std::string piece = "piece " + std::to_string(r);
    if (m.vertices.size() != s.own_vertices + s.other_vertices.size())
      fail(piece + " has " + std::to_string(m.vertices.size()) + " vertices, the manifest says " +
           std::to_string(s.own_vertices + s.other_vertices.size()));
    if (whole.t2v.size() != s.first_triangle) fail(piece + "'s first triangle is not where the pieces before it end");
    if (whole.e2v.size() != s.first_edge) fail(piece + "'s first edge is not where the pieces before it end");
    std::vector<std::uint32_t> global(m.vertices.size());
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      const std::uint64_t g = i < s.own_vertices ? s.first_vertex + i : s.other_vertices[i - s.own_vertices];
      if (g >= vertices) fail(piece + ": vertex id " + std::to_string(g) + " is out of range");
      global[i] = static_cast<std::uint32_t>(g);
      const int ref = i < m.vertex_refs.size() ? m.vertex_refs[i] : 0;
      if (!seen[g]) {
        seen[g] = 1;
        whole.vertices[g] = m.vertices[i];
        whole.vertex_refs[g] = ref;
      } else if (whole.vertices[g] != m.vertices[i] || whole.vertex_refs[g] != ref) {
        fail(piece + " and an earlier piece disagree on vertex " + std::to_string(g));
      }
    }
    for (std::size_t t = 0; t < m.t2v.size(); ++t) {
      whole.t2v.push_back({global[m.t2v[t][0]], global[m.t2v[t][1]], global[m.t2v[t][2]]});
      whole.triangle_refs.push_back(t < m.triangle_refs.size() ? m.triangle_refs[t] : 0);
    }
    const auto e0 = static_cast<std::uint32_t>(whole.e2v.size());
    for (std::size_t e = 0; e < m.e2v.size(); ++e) {
      whole.e2v.push_back({global[m.e2v[e][0]], global[m.e2v[e][1]]});
      whole.edge_refs.push_back(e < m.edge_refs.size() ? m.edge_refs[e] : 0);
    }
    for (const std::uint32_t c : m.corners) whole.corners.push_back(global[c]);
    for (const std::uint32_t v : m.required_vertices) whole.required_vertices.push_back(global[v]);
    for (const std::uint32_t e : m.required_edges) whole.required_edges.push_back(e0 + e);
    if (r == 0) whole.source = m.source;
    m = Mesh{};
  }
  if (whole.t2v.size() != triangles) fail("the pieces have " + std::to_string(whole.t2v.size()) + " triangles, the manifest says " + std::to_string(triangles));
  for (std::uint64_t g = 0; g < vertices; ++g)
    if (!seen[g]) fail("vertex " + std::to_string(g) + " is in no piece");
  for (auto* list : {&whole.corners, &whole.required_vertices}) {
    std::sort(list->begin(), list->end());
    list->erase(std::unique(list->begin(), list->end()), list->end());
  }
  return whole;
}

std::uint64_t count_of(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number_unsigned())
    throw InvalidInput(std::string("the manifest has no count '") + key + "'", {where, 0, key});
  return j[key].get<std::uint64_t>();
}

}  // namespace

std::string parts_manifest_json(const PartitionedResult& run, const std::vector<std::vector<std::string>>& files) {
  json j;
  j["format"] = "bitemesh parts 1";
  j["vertices"] = run.vertices;
  j["triangles"] = run.triangles;
  j["edges"] = run.edges;
  j["protection_vertices"] = run.protection;
  json pieces = json::array();
  for (const PieceSummary& p : run.pieces) {
    json o;
    o["rank"] = p.rank;
    o["files"] = static_cast<std::size_t>(p.rank) < files.size() ? files[static_cast<std::size_t>(p.rank)] : std::vector<std::string>{};
    o["vertices"] = p.vertices;
    o["triangles"] = p.triangles;
    o["edges"] = p.edges;
    o["first_vertex"] = p.first_vertex;
    o["own_vertices"] = p.own_vertices;
    o["first_triangle"] = p.first_triangle;
    o["first_edge"] = p.first_edge;
    o["subregions"] = p.subregions;
    o["other_vertices"] = p.other_vertices;
    pieces.push_back(std::move(o));
  }
  j["pieces"] = std::move(pieces);
  // Who holds each shared vertex: the piece of its own range, and every piece that lists it.
  std::map<std::uint64_t, std::vector<int>> holders;
  for (const PieceSummary& p : run.pieces)
    for (const std::uint64_t g : p.other_vertices) holders[g].push_back(p.rank);
  std::map<std::pair<int, int>, json> shared;
  for (auto& [g, ranks] : holders) {
    const int in_range = g >= run.protection ? range_owner(run.pieces, g) : -1;
    if (in_range >= 0) ranks.push_back(in_range);
    std::sort(ranks.begin(), ranks.end());
    ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
    const int owner = in_range >= 0 ? in_range : ranks.front();
    for (std::size_t a = 0; a < ranks.size(); ++a)
      for (std::size_t b = a + 1; b < ranks.size(); ++b) {
        const PieceSummary& pa = run.pieces[static_cast<std::size_t>(ranks[a])];
        const PieceSummary& pb = run.pieces[static_cast<std::size_t>(ranks[b])];
        shared[{ranks[a], ranks[b]}].push_back({g, local_of(pa, g), local_of(pb, g), owner});
      }
  }
  json interfaces = json::array();
  for (auto& [key, rows] : shared) {
    json o;
    o["pieces"] = {key.first, key.second};
    o["columns"] = {"global", "local_first", "local_second", "owner"};
    o["shared"] = std::move(rows);
    interfaces.push_back(std::move(o));
  }
  j["interfaces"] = std::move(interfaces);
  return j.dump(1);
}

Mesh merge_pieces(const std::string& manifest_path) {
  std::ifstream in(manifest_path);
  if (!in) throw InvalidInput("cannot open the manifest", {manifest_path, 0, ""});
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InvalidInput(std::string("not a JSON manifest: ") + e.what(), {manifest_path, 0, ""});
  }
  if (!j.is_object() || j.value("format", std::string()) != "bitemesh parts 1")
    throw InvalidInput("not a bitemesh parts manifest (its format is not 'bitemesh parts 1')", {manifest_path, 0, "format"});
  const std::uint64_t vertices = count_of(j, "vertices", manifest_path), triangles = count_of(j, "triangles", manifest_path);
  if (!j.contains("pieces") || !j["pieces"].is_array() || j["pieces"].empty())
    throw InvalidInput("the manifest lists no pieces", {manifest_path, 0, "pieces"});
  const std::filesystem::path dir = std::filesystem::path(manifest_path).parent_path();
  std::vector<PieceSummary> summaries;
  std::vector<Mesh> meshes;
  for (const json& p : j["pieces"]) {
    const std::string where = manifest_path + " (piece " + std::to_string(summaries.size()) + ")";
    try {
      PieceSummary s;
      s.rank = static_cast<int>(summaries.size());
      s.vertices = count_of(p, "vertices", where);
      s.first_vertex = count_of(p, "first_vertex", where);
      s.own_vertices = count_of(p, "own_vertices", where);
      s.first_triangle = count_of(p, "first_triangle", where);
      s.first_edge = count_of(p, "first_edge", where);
      if (!p.contains("other_vertices") || !p["other_vertices"].is_array())
        throw InvalidInput("a piece has no other_vertices", {where, 0, "other_vertices"});
      s.other_vertices = p["other_vertices"].get<std::vector<std::uint64_t>>();
      if (!std::is_sorted(s.other_vertices.begin(), s.other_vertices.end()))
        throw InvalidInput("a piece's other_vertices are not increasing", {where, 0, "other_vertices"});
      std::string file;
      for (const json& f : p.value("files", json::array())) {
        const std::string name = f.get<std::string>();
        if (name.ends_with(".mesh") || name.ends_with(".meshb")) {
          file = (dir / name).string();
          break;
        }
      }
      if (file.empty())
        throw InvalidInput("a piece has no .mesh or .meshb file to merge (write the pieces with -o STEM.mesh)", {where, 0, "files"});
      meshes.push_back(read_mesh_path(file));
      summaries.push_back(std::move(s));
    } catch (const json::exception& e) {  // a value of the wrong type
      throw InvalidInput(std::string("a piece's entry is malformed: ") + e.what(), {where, 0, ""});
    }
  }
  return assemble(summaries, meshes, vertices, triangles, manifest_path);
}

Mesh assemble_pieces(const PartitionedResult& rank0, std::vector<MeshPiece> pieces) {
  std::vector<Mesh> meshes;
  for (MeshPiece& p : pieces) meshes.push_back(std::move(p.mesh));
  return assemble(rank0.pieces, meshes, rank0.vertices, rank0.triangles, "pieces");
}

}  // namespace bitemesh::parallel
