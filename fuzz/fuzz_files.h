#pragma once

// Shared by the fuzz targets: the parsers take paths, so each input is written to a file in a
// per-process scratch folder (memory-backed /dev/shm where there is one) and parsed from there.
// The folder is removed at exit; an input that crashes leaves it behind, which is harmless.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.h"

namespace bodies::fuzz {

// The scratch folder of this process, created on first use.
inline const std::filesystem::path& ScratchFolder() {
  static const std::filesystem::path folder = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path base =
        fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path path = base / ("bodies-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(path);
    std::atexit([] {
      std::error_code ignored;
      fs::remove_all(ScratchFolder(), ignored);
    });
    return path;
  }();
  return folder;
}

// Writes `bytes` to ScratchFolder()/relative (creating its folders) and returns the path.
inline std::string WriteFile(const std::string& relative, std::string_view bytes) {
  const std::filesystem::path path = ScratchFolder() / relative;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path.string();
}

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs `parse`; bad input must surface as InputError (core/error.h), the one error channel of the
// I/O boundary. Any other exception escapes and libFuzzer reports it as a crash, as it does a
// sanitizer finding or a BODIES_CHECK abort.
template <class Parse>
void ExpectOnlyInputErrors(Parse&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
}

}  // namespace bodies::fuzz
