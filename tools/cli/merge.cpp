// SPDX-License-Identifier: BSD-3-Clause
// bitemesh merge: the pieces of a partitioned run (bitemesh-mpi --partitioned) put together into
// the mesh that one process writes.
#include <cstdio>
#include <iostream>

#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/parallel/partitioned.hpp"
#include "common.hpp"

namespace bitemesh::cli {

int run_merge(const std::vector<std::string>& args) {
  std::string manifest;
  std::vector<std::string> outputs;
  bool quiet = false;
  po::options_description opts("bitemesh merge options");
  opts.add_options()("help,h", "this help")(
      "output,o", po::value(&outputs)->composing(), "output file, repeatable; format by extension: .mesh .meshb .msh .vtu .node .svg")(
      "quiet,q", po::bool_switch(&quiet), "print nothing but errors");
  po::options_description hidden;
  hidden.add_options()("manifest", po::value(&manifest));
  po::positional_options_description pos;
  pos.add("manifest", 1);
  po::options_description all;
  all.add(opts).add(hidden);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
  po::notify(vm);
  if (vm.count("help")) {
    std::cout << "bitemesh merge STEM.parts.json -o whole.mesh: the pieces that bitemesh-mpi --partitioned wrote (their\n"
                 ".mesh or .meshb files, beside the manifest), put together by their vertex ids into the mesh that one\n"
                 "process writes with the same options: written as .mesh, byte for byte the same file.\n\n"
              << opts << "\nExample:\n  mpirun -n 4 bitemesh-mpi mesh square --size 0.002 --partitioned -o sq.mesh\n"
                         "  bitemesh merge sq.parts.json -o whole.mesh\n";
    return kExitOk;
  }
  if (manifest.empty()) throw po::error("give the manifest, STEM.parts.json");
  if (outputs.empty()) throw po::error("give an output, -o whole.mesh");
  const Mesh mesh = parallel::merge_pieces(manifest);
  for (const std::string& out : outputs) write_mesh(mesh, out);
  if (quiet) return kExitOk;
  std::printf("bitemesh merge: %s: %zu vertices, %zu triangles, %zu boundary edges\n", manifest.c_str(), mesh.vertices.size(),
              mesh.t2v.size(), mesh.e2v.size());
  for (const std::string& out : outputs) std::printf("  wrote      %s\n", out.c_str());
  return kExitOk;
}

}  // namespace bitemesh::cli
