// SPDX-License-Identifier: BSD-3-Clause
// The bitemesh command line: `bitemesh mesh` runs the pipeline (control spacing, biting,
// triangulation, quality); `spacing`, `quality`, `demo` and `info` expose its parts. One file per
// command; this one dispatches and maps errors to exit codes.
//
// Exit codes: 0 ok; 1 bad usage; 2 bad input (the message names the file, line or entity); 3 the
// size budget refused the request; 4 internal error (error.hpp's exit_code()).
#include <signal.h>

#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/error.hpp"
#ifdef BITEMESH_MPI_DRIVER
#include "bitemesh/parallel/mpi.hpp"
#endif
#include "common.hpp"

using namespace bitemesh;
using namespace bitemesh::cli;

namespace {

void usage(std::ostream& out) {
  out << "usage: bitemesh <command> [options]\n\n"
         "Anisotropic triangle meshes by ellipse biting.\n\n"
         "Commands:\n"
         "  mesh    mesh a domain for a metric: the main job (try: bitemesh mesh naca0012 --metric wall\n"
         "          -o naca.msh -o naca.svg)\n"
         "  quality judge any mesh against a metric\n"
         "  merge   put the pieces of a partitioned run (bitemesh-mpi mesh --partitioned) together\n"
         "  demo    the metric algebra of Section 4 on two metrics (sum, intersection, union,\n"
         "          with radii and angles)\n"
         "  spacing read a domain and a metric, build the control spacing, print its budget\n"
         "  info    version, build options and dependency versions\n\n"
         "Run 'bitemesh <command> --help' for the options of a command.\n";
}


// SIGINT / SIGTERM: remove the temporary files of the outputs being written, then die of the
// signal as if unhandled (exit status 128 + signal for the shell). Outputs are renamed into place
// only once complete (atomic_file.hpp), so what exists under a final name is whole.
extern "C" void on_terminating_signal(int sig) {
  remove_partial_outputs();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_signal_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_terminating_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

#ifdef BITEMESH_MPI_DRIVER
// MPI for the whole run; only rank 0 speaks: the others' messages would repeat its own (every
// error in a process's share reaches rank 0, see parallel/mpi.hpp).
struct MpiSession {
  MpiSession(int* argc, char*** argv) {
    MPI_Init(argc, argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank != 0) std::cerr.setstate(std::ios::badbit);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};
#endif

int main(int argc, char** argv) {
#ifdef BITEMESH_MPI_DRIVER
  const MpiSession mpi(&argc, &argv);
#endif
  install_signal_cleanup();
  if (argc < 2) {
    usage(std::cerr);
    return kExitUsage;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (command == "demo") return run_demo(args);
    if (command == "info") return run_info(args);
    if (command == "spacing") return run_spacing(args);
    if (command == "mesh") return run_mesh(args);
    if (command == "quality") return run_quality(args);
    if (command == "merge") return run_merge(args);
    if (command == "--help" || command == "-h" || command == "help") {
      usage(std::cout);
      return kExitOk;
    }
    std::cerr << "bitemesh: unknown command '" << command << "'\n\n";
    usage(std::cerr);
    return kExitUsage;
  } catch (const po::error& e) {
    std::cerr << "bitemesh " << command << ": " << e.what() << "\n";
    return kExitUsage;
  } catch (...) {
    // error.hpp's classification, shared with the C API and the MPI driver.
    const Failure failure = classify(std::current_exception());
    std::cerr << "bitemesh " << command << ": " << user_message(failure) << "\n";
    return exit_code(failure.kind);
  }
}
