// SPDX-License-Identifier: BSD-3-Clause
// bitemesh info: the version and the build, for bug reports.
#include <Eigen/Core>
#include <boost/version.hpp>

#include <cstdio>
#include <iostream>

#include "bitemesh/core/version.hpp"
#include "common.hpp"

namespace bitemesh::cli {

int run_info(const std::vector<std::string>& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << "bitemesh info: the version, the build options and the versions of the libraries bitemesh was\n"
                 "built with (for bug reports and for checking an installation).\n\nExample:\n  bitemesh info\n";
    return kExitOk;
  }
  if (!args.empty()) throw po::error("bitemesh info takes no arguments");
  std::printf("bitemesh %s\n", version());
  std::printf("  build type   %s\n", BITEMESH_BUILD_TYPE);
  std::printf("  compiler     %s\n", BITEMESH_COMPILER);
  std::printf("  sanitizers   %s\n", *BITEMESH_SANITIZE_FLAGS ? BITEMESH_SANITIZE_FLAGS : "none");
  std::printf("  Eigen        %d.%d.%d\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  std::printf("  Boost        %d.%d.%d\n", BOOST_VERSION / 100000, BOOST_VERSION / 100 % 1000,
              BOOST_VERSION % 100);
  return kExitOk;
}

}  // namespace bitemesh::cli
