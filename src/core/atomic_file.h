#pragma once

// Atomic output: write to a temporary sibling, then rename over the destination, so a reader never
// sees a half-written file and a failure leaves the old file (or nothing) in place.

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace bodies {

// Calls write(stream) on a temporary file next to `path`, then renames it to `path`. Throws
// InputError naming `path` when the folder does not exist or is not writable, OutputError when
// the write itself fails (disk full, a file size limit); on any exception the temporary file is
// removed.
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Same, for bytes already in memory.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

// An output folder written whole (a sequence, a fit result): files go into a hidden sibling
// staging folder, which Publish() renames over the destination; an unpublished staging folder is
// removed by the destructor, so a failure leaves the old folder (or nothing) in place.
class StagedFolder {
 public:
  // InputError naming `folder` when its parent does not exist, the staging folder cannot be
  // created, or `folder` exists and is neither empty nor holds `marker_file` (a previous output of
  // the same kind: anything else is never replaced).
  StagedFolder(const std::string& folder, const std::string& marker_file);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  void Publish();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool published_ = false;
};

}  // namespace bodies
