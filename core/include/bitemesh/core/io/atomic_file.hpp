// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Writing output files so that an interrupted run never leaves a partial file under the final
/// name: the content goes to a temporary file in the same directory, which is renamed over the
/// target only once it is complete and flushed.

#include <cstddef>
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

/// Removes the temporary files of the writes in progress, in this process, on any thread. For a
/// SIGINT or SIGTERM handler: it is async-signal-safe (it only reads a fixed table of names and
/// calls unlink), so that an interrupted run leaves neither a partial file under the final name
/// (that holds anyway) nor a temporary one beside it. A write whose temporary file was removed
/// fails with Error when it tries to rename it. A process-wide table of at most 64 names, each
/// under 4096 bytes; a write beyond that still works, but is not cleaned up.
void remove_partial_outputs() noexcept;

/// The temporary files being written now (for tests).
std::size_t partial_output_count() noexcept;

}  // namespace bitemesh
