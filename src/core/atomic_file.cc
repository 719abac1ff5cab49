#include "core/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace bodies {

void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) ThrowInputError(path, "folder does not exist");
  std::string temp_name = ".";
  temp_name.append(target.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  const fs::path temp = folder / temp_name;
  try {
    {
      std::ofstream out(temp, std::ios::binary | std::ios::trunc);
      if (!out) ThrowInputError(path, "cannot write (permission denied or read-only folder)");
      write(out);
      out.flush();
      if (!out) ThrowInputError(path, "write failed (disk full?)");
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

}  // namespace bodies
