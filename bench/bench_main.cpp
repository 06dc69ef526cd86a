// SPDX-License-Identifier: BSD-3-Clause
// Shared main of the benchmark executables: Google Benchmark's own, plus the revision and build
// type in the context block of the output, so a JSON record says what it measured.
#include <benchmark/benchmark.h>

#include "bitemesh_revision.h"  // generated at build time: BITEMESH_GIT_REVISION

int main(int argc, char** argv) {
  benchmark::AddCustomContext("bitemesh_git_revision", BITEMESH_GIT_REVISION);
  benchmark::AddCustomContext("bitemesh_build_type", BITEMESH_BUILD_TYPE);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
