// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the metric expressions (muparser). The first byte picks the form (sizes h1, h2,
// theta or matrix m11, m12, m22); the rest is up to three expressions separated by newlines. A field
// that parses must, at every sample point, either refuse (InvalidMetric) or give a valid metric,
// and at_many() must agree with at().
#include <sstream>
#include <vector>

#include "bitemesh/core/fields/metric_field.hpp"
#include "fuzz_common.hpp"

using namespace bitemesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto form = data[0] & 1 ? ExpressionField::Form::kMatrix : ExpressionField::Form::kSizes;
  std::vector<std::string> e{"1", "1", "0"};
  std::istringstream in(fuzz::text_of(data + 1, size - 1));
  std::string line;
  for (int i = 0; i < 3 && std::getline(in, line); ++i) e[i] = line;
  return fuzz::guarded([&] {
    const ExpressionField f(form, e[0], e[1], e[2]);
    const std::vector<Vec2> points{{0.0, 0.0}, {1.0, 0.5}, {-2.0, 3.0}, {1e-300, -1e300}};
    std::vector<Metric> one(points.size());
    bool all = true;
    for (std::size_t i = 0; i < points.size(); ++i) {
      try {
        one[i] = f.at(points[i]);
      } catch (const InvalidMetric&) {
        all = false;
        continue;
      }
      const Metric& m = one[i];
      fuzz::check(m.allFinite(), "a non-finite metric accepted");
      fuzz::check(m(0, 1) == m(1, 0), "an asymmetric metric accepted");
      fuzz::check(m(0, 0) > 0 && m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) > 0, "an indefinite metric accepted");
    }
    if (!all) return;
    std::vector<Metric> many(points.size());
    f.at_many(points, many);
    for (std::size_t i = 0; i < points.size(); ++i) fuzz::check(many[i] == one[i], "at_many() differs from at()");
  });
}
