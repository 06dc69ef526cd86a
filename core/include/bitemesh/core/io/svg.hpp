// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// An SVG picture of a triangle mesh: triangles coloured by a per-triangle value in [0, 1] (the
/// quality Q by default: red 0, yellow 0.5, green 1) with a legend, and the boundary edges drawn
/// thick. Looking at it shows what a mean hides.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh {

struct SvgOptions {
  double width_px = 1000.0;          ///< picture width; the height follows the aspect ratio
  std::string title = "bitemesh";    ///< written at the top left
  std::string value_name = "Q";      ///< the legend's label
  bool overwrite = true;             ///< see write_file_atomically
  /// Draw only this window (x0, x1, y0, y1) of the plane, e.g. a boundary layer; empty: everything.
  std::vector<double> window;
};

/// Writes the picture atomically.
/// \param values  #T values in [0, 1] to colour the triangles by (clamped), or empty for grey
/// \param boundary  edges to draw thick (e.g. Mesh::e2v)
void write_svg(std::span<const Vec2> vertices, std::span<const std::array<std::uint32_t, 3>> t2v,
               std::span<const double> values, std::span<const std::array<std::uint32_t, 2>> boundary,
               const std::string& path, const SvgOptions& options = {});

}  // namespace bitemesh
