#pragma once

// Atomic output: write to a temporary sibling, then rename over the destination, so a reader never
// sees a half-written file and a failure leaves the old file (or nothing) in place.

#include <functional>
#include <ostream>
#include <string>

namespace bodies {

// Calls write(stream) on a temporary file next to `path`, then renames it to `path`. Throws
// InputError naming `path` when the folder is not writable or the write fails; on any exception
// the temporary file is removed.
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Same, for bytes already in memory.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace bodies
