// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The peak resident memory of this process, for the benchmarks' bytes-per-triangle counters
// (issue 8; docs/memory.md). Linux /proc; 0 elsewhere.
#include <cstdio>
#include <string>

namespace bitemesh::bench {

// A field of /proc/self/status in bytes ("VmHWM": peak resident memory since the last reset,
// "VmRSS": current); 0 where /proc is not available.
inline double status_bytes(const char* key) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0.0;
  const std::string prefix = std::string(key) + ": %lf kB";
  char line[256];
  double kb = 0.0;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, prefix.c_str(), &kb) == 1) break;
  std::fclose(f);
  return kb * 1024.0;
}

// Writing 5 to clear_refs resets VmHWM to the current RSS (Linux).
inline void reset_peak_rss() {
  if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}

// Measures the resident memory that one call of `run` adds at its peak.
template <class Run>
double peak_added_bytes(Run&& run) {
  const double before = status_bytes("VmRSS");
  reset_peak_rss();
  run();
  return status_bytes("VmHWM") - before;
}

}  // namespace bitemesh::bench
