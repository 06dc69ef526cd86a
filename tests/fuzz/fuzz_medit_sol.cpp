// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the Medit .sol reader. The first byte is the vertex count the mesh would have; the
// rest is the file. What it returns must be one valid metric per vertex.
#include <sstream>

#include "bitemesh/core/io/medit_io.hpp"
#include "fuzz_common.hpp"

using namespace bitemesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t expected = data[0] % 32;
  return fuzz::guarded([&] {
    std::istringstream in(fuzz::text_of(data + 1, size - 1));
    const std::vector<Metric> ms = parse_medit_sol(in, "fuzz.sol", expected);
    fuzz::check(ms.size() == expected, "the metric count differs from the vertex count");
    for (const Metric& m : ms) {
      fuzz::check(m.allFinite(), "a non-finite metric");
      fuzz::check(m(0, 1) == m(1, 0), "an asymmetric metric");
      fuzz::check(m(0, 0) > 0 && m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) > 0, "a metric that is not positive definite");
    }
  });
}
