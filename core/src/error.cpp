// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/error.hpp"

#include <new>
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

Failure classify(const std::exception_ptr& e) {
  if (!e) return {};
  try {
    std::rethrow_exception(e);
  } catch (const InvalidInput& x) {
    const ErrorKind kind = dynamic_cast<const BudgetExceeded*>(&x)  ? ErrorKind::kBudget
                           : dynamic_cast<const InvalidMetric*>(&x) ? ErrorKind::kInvalidMetric
                           : dynamic_cast<const InvalidDomain*>(&x) ? ErrorKind::kInvalidDomain
                                                                    : ErrorKind::kInvalidInput;
    return {kind, x.what(), x.reason(), x.where()};
  } catch (const InternalError& x) {
    return {ErrorKind::kInternal, x.what(), {}, {}};
  } catch (const UndefinedOperation& x) {
    return {ErrorKind::kUndefined, x.what(), {}, {}};
  } catch (const Error& x) {
    return {ErrorKind::kError, x.what(), {}, {}};
  } catch (const std::bad_alloc&) {
    return {ErrorKind::kMemory, "out of memory", {}, {}};
  } catch (const std::exception& x) {
    return {ErrorKind::kOther, x.what(), {}, {}};
  } catch (...) {
    return {ErrorKind::kOther, "unknown exception", {}, {}};
  }
}

void rethrow(const Failure& f) {
  switch (f.kind) {
    case ErrorKind::kInvalidInput: throw InvalidInput(f.reason, f.where);
    case ErrorKind::kInvalidDomain: throw InvalidDomain(f.reason, f.where);
    case ErrorKind::kInvalidMetric: throw InvalidMetric(f.reason, f.where);
    case ErrorKind::kBudget: throw BudgetExceeded(f.reason, f.where);
    case ErrorKind::kUndefined: throw UndefinedOperation(f.what);
    case ErrorKind::kInternal: throw InternalError(f.what);
    case ErrorKind::kMemory: throw std::bad_alloc();
    case ErrorKind::kNone: throw InternalError("rethrow() of no failure");
    case ErrorKind::kError:
    case ErrorKind::kOther: break;
  }
  throw Error(f.what);
}

int exit_code(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kNone: return 0;
    case ErrorKind::kInvalidInput:
    case ErrorKind::kInvalidDomain:
    case ErrorKind::kInvalidMetric:
    case ErrorKind::kUndefined:
    case ErrorKind::kError: return 2;
    case ErrorKind::kBudget:
    case ErrorKind::kMemory: return 3;
    case ErrorKind::kInternal:
    case ErrorKind::kOther: break;
  }
  return 4;
}

std::string user_message(const Failure& f) {
  switch (f.kind) {
    case ErrorKind::kInternal: return "internal error (a bug; please report it with the input): " + f.what;
    case ErrorKind::kOther: return "internal error: " + f.what;
    case ErrorKind::kMemory: return "out of memory (lower the vertex limit, or coarsen the metric)";
    default: return f.what;
  }
}

}  // namespace bitemesh
