// SPDX-License-Identifier: BSD-3-Clause
// What the commands share (common.hpp).
#include "common.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "bitemesh/core/error.hpp"

namespace bitemesh::cli {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double deg(double rad) { return rad * 180.0 / M_PI; }
double rad(double deg) { return deg * M_PI / 180.0; }

std::vector<double> parse_numbers(const std::string& text, const std::string& option, const std::string& expected) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(x))
      throw InvalidInput("'" + item + "' is not a number; expected " + expected, {{}, 0, "--" + option});
    v.push_back(x);
  }
  return v;
}

po::variables_map parse_mmg_style(const std::vector<std::string>& args, const po::options_description& opts,
                                  const char* positional) {
  po::positional_options_description pos;
  pos.add(positional, 1);
  po::variables_map vm;
  const int style = (po::command_line_style::default_style & ~po::command_line_style::allow_guessing) |
                    po::command_line_style::allow_long_disguise;
  po::store(po::command_line_parser(args).options(opts).positional(pos).style(style).run(), vm);
  return vm;
}

void check_output(const std::string& path, const std::vector<std::string>& inputs) {
  static const char* kExtensions[] = {".mesh", ".meshb", ".msh", ".vtu", ".node", ".svg"};
  bool known = false;
  for (const char* e : kExtensions) known = known || ends_with(path, e);
  if (!known) throw InvalidInput("unknown output format (use .mesh, .meshb, .msh, .vtu, .node or .svg)", {path, 0, "output"});
  check_writable(path, inputs);
}

void check_writable(const std::string& path, const std::vector<std::string>& inputs) {
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InvalidInput("is a directory", {path, 0, "output"});
  for (const std::string& in : inputs) {
    struct stat si {};
    if (!in.empty() && stat(in.c_str(), &si) == 0 && stat(path.c_str(), &st) == 0 && si.st_ino == st.st_ino &&
        si.st_dev == st.st_dev)
      throw InvalidInput("is also an input file: bitemesh never overwrites its input", {path, 0, "output"});
  }
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (access(dir.c_str(), W_OK) != 0) throw InvalidInput("the directory '" + dir + "' does not exist or is not writable", {path, 0, "output"});
}

ProgressBar::ProgressBar(bool enabled)
    : enabled_(enabled && isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()) {}

void ProgressBar::update(std::string_view stage, double fraction) {
  if (!enabled_) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (t < 1.0) return;
  const int pct = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0 + 0.5);
  const int bar = pct / 5;
  std::fprintf(stderr, "\r  %-13.*s [%.*s%*s] %3d%%", static_cast<int>(stage.size()), stage.data(), bar,
               "####################", 20 - bar, "", pct);
  std::fflush(stderr);
  shown_ = true;
}

void ProgressBar::finish() {
  if (shown_) std::fprintf(stderr, "\r%60s\r", "");
  shown_ = false;
}

}  // namespace bitemesh::cli
