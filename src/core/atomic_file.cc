#include "core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace bodies {
namespace {

// ".NAME" + suffix + pid, built with append: GCC 12 warns (-Wrestrict, a false positive) on the
// operator+ chain.
std::string HiddenSibling(const std::filesystem::path& target, const char* suffix) {
  std::string name = ".";
  name.append(target.filename().string()).append(suffix).append(std::to_string(::getpid()));
  return name;
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) ThrowInputError(path, "folder does not exist");
  const fs::path temp = folder / HiddenSibling(target, ".tmp");
  try {
    {
      std::ofstream out(temp, std::ios::binary | std::ios::trunc);
      if (!out) ThrowInputError(path, "cannot write (permission denied or read-only folder)");
      errno = 0;
      write(out);
      out.flush();
      // A stream does not say why it failed; errno holds the last system call's reason (ENOSPC,
      // EFBIG past ulimit -f, EIO).
      if (!out)
        ThrowOutputError(path, std::string("write failed: ") +
                                   (errno != 0 ? std::strerror(errno) : "I/O error"));
      out.close();
      if (out.fail())
        ThrowOutputError(path, "write failed on close: " + std::string(std::strerror(errno)));
    }
    fs::rename(temp, target, ec);
    if (ec) ThrowInputError(path, "cannot rename temporary file: " + ec.message());
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

StagedFolder::StagedFolder(const std::string& folder, const std::string& marker_file)
    : target_(folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_, ec)) ThrowInputError(folder, "exists and is not a folder");
    if (!fs::is_empty(target_, ec) && !fs::exists(target_ / marker_file, ec))
      ThrowInputError(folder, "exists and is not a previous output (no " + marker_file +
                                  "); refusing to replace it");
  }
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) ThrowInputError(folder, "parent folder does not exist");
  staging_ = parent / HiddenSibling(target_, ".partial");
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) ThrowInputError(folder, "cannot create the output folder: " + ec.message());
}

StagedFolder::~StagedFolder() {
  std::error_code ec;
  if (!published_) std::filesystem::remove_all(staging_, ec);
}

void StagedFolder::Publish() {
  namespace fs = std::filesystem;
  const fs::path old = staging_.parent_path() / HiddenSibling(target_, ".old");
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    fs::rename(target_, old, ec);
    if (ec) ThrowInputError(target_.string(), "cannot replace: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) ThrowInputError(target_.string(), "cannot publish: " + ec.message());
  published_ = true;
  fs::remove_all(old, ec);
}

}  // namespace bodies
