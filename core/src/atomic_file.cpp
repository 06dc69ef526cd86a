#include "bitemesh/core/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "bitemesh/core/error.hpp"

namespace bitemesh {

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& body, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path + ": is a directory, not a file to write");
  if (!overwrite && fs::exists(path, ec)) throw Error(path + ": exists already (not overwritten)");
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot write here (" + std::strerror(errno) + ")");
    try {
      body(out);
    } catch (...) {
      out.close();
      std::remove(tmp.c_str());  // an interrupted write leaves nothing behind
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw Error(path + ": writing failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(path + ": cannot replace the file (" + why + ")");
  }
}

}  // namespace bitemesh
