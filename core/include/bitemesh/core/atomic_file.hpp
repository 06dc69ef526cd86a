#pragma once
/// \file
/// Writing output files so that an interrupted run never leaves a partial file under the final
/// name: the content goes to a temporary file in the same directory, which is renamed over the
/// target only once it is complete and flushed.

#include <functional>
#include <ostream>
#include <string>

namespace bitemesh {

/// Writes `path` atomically: `body` writes the content to the stream it is given.
/// \param overwrite  if false and `path` exists, nothing is written and Error is thrown (so that an
///                   input is never replaced unless the user asked for it)
/// \throws Error naming the path if it cannot be written (a directory, no permission, a full disk)
///         or if it exists and overwrite is false; the temporary file is removed then.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& body, bool overwrite = true);

}  // namespace bitemesh
