// SPDX-License-Identifier: BSD-3-Clause
// The driver of a fuzz target outside libFuzzer: runs every file given (or every file in a given
// directory) through LLVMFuzzerTestOneInput once. CTest uses it to replay tests/fuzz/corpus in the
// plain and sanitizer builds, with no fuzzing time; a finding aborts, which fails the test.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int replay(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "%s: cannot open the file\n", file.c_str());
    return 1;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::size_t n = 0;
  int failed = 0;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    if (fs::is_directory(arg)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(arg))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());  // a fixed order, so a failure repeats
      for (const auto& f : files) failed += replay(f), ++n;
    } else {
      failed += replay(arg), ++n;
    }
  }
  if (n == 0) {
    std::fprintf(stderr, "usage: %s FILE_OR_DIRECTORY...: no input given\n", argv[0]);
    return 1;
  }
  std::printf("replayed %zu inputs\n", n);
  return failed == 0 ? 0 : 1;
}
