// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/io/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/error.hpp"

#include <string>

namespace bitemesh {
namespace {

// Red (0) -> yellow (0.5) -> green (1).
std::string colour(double q) {
  q = std::clamp(q, 0.0, 1.0);
  const int r = q < 0.5 ? 215 : static_cast<int>(215 - (q - 0.5) * 2 * 189);
  const int g = q < 0.5 ? static_cast<int>(48 + q * 2 * 167) : static_cast<int>(215 - (q - 0.5) * 2 * 65);
  const int b = q < 0.5 ? 39 : static_cast<int>(39 + (q - 0.5) * 2 * 59);
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

}  // namespace

void write_svg(std::span<const Vec2> v, std::span<const std::array<std::uint32_t, 3>> t2v, std::span<const double> values,
               std::span<const std::array<std::uint32_t, 2>> boundary, const std::string& path, const SvgOptions& o) {
  Vec2 lo(0, 0), hi(1, 1);
  const bool windowed = o.window.size() == 4;
  if (!o.window.empty() && (!windowed || !(o.window[1] > o.window[0]) || !(o.window[3] > o.window[2])))
    throw InvalidInput("the window must be x0,x1,y0,y1 with x0 < x1 and y0 < y1", {path, 0, "svg window"});
  if (windowed) {
    lo = Vec2(o.window[0], o.window[2]);
    hi = Vec2(o.window[1], o.window[3]);
  } else if (!v.empty()) {
    lo = v[0];
    hi = v[0];
    for (const Vec2& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  // The triangles in view (all of them without a window).
  auto in_view = [&](const Vec2& a, const Vec2& b, const Vec2& c) {
    if (!windowed) return true;
    const Vec2 l = a.cwiseMin(b).cwiseMin(c), h = a.cwiseMax(b).cwiseMax(c);
    return l.x() <= hi.x() && l.y() <= hi.y() && h.x() >= lo.x() && h.y() >= lo.y();
  };
  std::size_t shown = 0;
  for (const auto& tri : t2v) shown += in_view(v[tri[0]], v[tri[1]], v[tri[2]]);
  const double w = std::max(hi.x() - lo.x(), 1e-300), h = std::max(hi.y() - lo.y(), 1e-300);
  const double margin = 20.0, legend = 60.0;
  const double scale = (o.width_px - 2 * margin) / w;
  const double height = h * scale + 2 * margin + legend;
  auto X = [&](const Vec2& p) { return margin + (p.x() - lo.x()) * scale; };
  auto Y = [&](const Vec2& p) { return margin + legend + (hi.y() - p.y()) * scale; };  // y up
  // Thin strokes stay visible on large meshes without hiding small ones.
  const double stroke = std::clamp(0.6 * o.width_px / std::sqrt(static_cast<double>(shown) + 1.0) / 20.0, 0.05, 0.8);
  write_file_atomically(path, [&](std::ostream& f) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n",
                  o.width_px, height, o.width_px, height);
    f << buf << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    f << "<text x=\"" << margin << "\" y=\"20\" font-family=\"sans-serif\" font-size=\"14\">" << o.title << " ("
      << t2v.size() << " triangles" << (windowed ? ", " + std::to_string(shown) + " in view" : std::string()) << ")</text>\n";
    if (windowed) {
      std::snprintf(buf, sizeof buf, "<clipPath id=\"view\"><rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\"/></clipPath>\n",
                    margin, margin + legend, (hi.x() - lo.x()) * scale, (hi.y() - lo.y()) * scale);
      f << buf;
    }
    // Legend: a colour bar from 0 to 1.
    for (int k = 0; k < 20; ++k) {
      std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"30\" width=\"12\" height=\"12\" fill=\"%s\"/>\n", margin + 12.0 * k,
                    colour((k + 0.5) / 20.0).c_str());
      f << buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"56\" font-family=\"sans-serif\" font-size=\"11\">%s 0</text>"
                  "<text x=\"%.1f\" y=\"56\" font-family=\"sans-serif\" font-size=\"11\">1</text>\n",
                  margin, o.value_name.c_str(), margin + 12.0 * 20 - 6);
    f << buf;
    std::snprintf(buf, sizeof buf, "<g stroke=\"#333\" stroke-width=\"%.3f\" stroke-linejoin=\"round\"%s>\n", stroke,
                  windowed ? " clip-path=\"url(#view)\"" : "");
    f << buf;
    for (std::size_t t = 0; t < t2v.size(); ++t) {
      const auto& tri = t2v[t];
      if (!in_view(v[tri[0]], v[tri[1]], v[tri[2]])) continue;
      std::snprintf(buf, sizeof buf, "<polygon points=\"%.2f,%.2f %.2f,%.2f %.2f,%.2f\" fill=\"%s\"/>\n", X(v[tri[0]]),
                    Y(v[tri[0]]), X(v[tri[1]]), Y(v[tri[1]]), X(v[tri[2]]), Y(v[tri[2]]),
                    t < values.size() ? colour(values[t]).c_str() : "#d8d8d8");
      f << buf;
    }
    f << "</g>\n<g stroke=\"black\" stroke-width=\"" << std::max(1.0, 3 * stroke) << "\" stroke-linecap=\"round\""
      << (windowed ? " clip-path=\"url(#view)\"" : "") << ">\n";
    for (const auto& e : boundary) {
      if (!in_view(v[e[0]], v[e[1]], v[e[1]])) continue;
      std::snprintf(buf, sizeof buf, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", X(v[e[0]]), Y(v[e[0]]),
                    X(v[e[1]]), Y(v[e[1]]));
      f << buf;
    }
    f << "</g>\n</svg>\n";
  }, o.overwrite);
}

}  // namespace bitemesh
