// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// What the commands of the bitemesh command line share: option parsing in mmg2d's spelling, the
// checks of output paths, and the progress bar. The commands themselves are one file each.
#include <boost/program_options.hpp>

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

namespace bitemesh::cli {

namespace po = boost::program_options;

constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;  // the command line itself is wrong; the other codes: exit_code() (error.hpp)

int run_demo(const std::vector<std::string>& args);
int run_info(const std::vector<std::string>& args);
int run_spacing(const std::vector<std::string>& args);
int run_mesh(const std::vector<std::string>& args);
int run_quality(const std::vector<std::string>& args);
int run_merge(const std::vector<std::string>& args);

bool ends_with(const std::string& s, const std::string& suffix);
double deg(double rad);
double rad(double deg);

// A comma-separated list of finite numbers given to --option; `expected` names the form.
// \throws InvalidInput naming the option.
std::vector<double> parse_numbers(const std::string& text, const std::string& option, const std::string& expected);

// The options of a subcommand that also takes mmg2d's single-dash spellings (-sol, -out, -hmin):
// long options may be given with one dash, and abbreviations are not guessed (so that -o stays
// -o). `positional` names the option that a bare first argument fills.
po::variables_map parse_mmg_style(const std::vector<std::string>& args, const po::options_description& opts,
                                  const char* positional);

// Fails early, before any meshing, if `path` cannot be an output: an unknown extension, a
// directory, a missing or unwritable parent directory, or one of the input files.
void check_output(const std::string& path, const std::vector<std::string>& inputs);
// The same without the extension check (a .sol written beside a mesh).
void check_writable(const std::string& path, const std::vector<std::string>& inputs);

// A progress bar on stderr, shown only on a terminal and only once a run has taken a second.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  void update(std::string_view stage, double fraction);
  void finish();

 private:
  bool enabled_, shown_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace bitemesh::cli
