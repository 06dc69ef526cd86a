// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: Triangle's .poly reader, then the domain validator on what it read.
#include <sstream>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/io/poly_io.hpp"
#include "fuzz_common.hpp"

using namespace bitemesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::guarded([&] {
    std::istringstream in(fuzz::text_of(data, size));
    // A vertex count of 0 sends the reader to fuzz.node beside the name: none exists there.
    const Domain d = parse_poly(in, "/nonexistent-fuzz-dir/fuzz.poly");
    const std::size_t nv = d.vertices.size();
    fuzz::check(d.vertex_markers.size() == nv, "one marker per vertex");
    fuzz::check(d.segment_markers.size() == d.segments.size(), "one marker per segment");
    for (const auto& s : d.segments) fuzz::check(s[0] < nv && s[1] < nv, "a segment end out of range");
    for (const auto& p : d.vertices) fuzz::check(std::isfinite(p.x()) && std::isfinite(p.y()), "a non-finite vertex");
    for (const auto& h : d.holes) fuzz::check(std::isfinite(h.x()) && std::isfinite(h.y()), "a non-finite hole");
    validate_domain(d);  // throws InvalidDomain, or the domain is meshable
  });
}
