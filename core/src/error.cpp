#include "bitemesh/core/error.hpp"

#include <utility>

namespace bitemesh {
namespace {

std::string format_location(const std::string& reason, const InputLocation& where) {
  std::string out;
  if (!where.file.empty()) {
    out += where.file;
    if (where.line > 0) {
      out += ':';
      out += std::to_string(where.line);
    }
    out += ": ";
  } else if (where.line > 0) {
    out += "line ";
    out += std::to_string(where.line);
    out += ": ";
  }
  if (!where.entity.empty()) {
    out += where.entity;
    out += ": ";
  }
  out += reason;
  return out;
}

}  // namespace

InvalidInput::InvalidInput(std::string reason, InputLocation where)
    : Error(format_location(reason, where)), reason_(std::move(reason)), where_(std::move(where)) {}

}  // namespace bitemesh
