#pragma once
// Test support for the end-to-end tests of the command line (never linked into the program):
// the program run as a user would, a fresh folder per test, and the files a run leaves.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "testing/run_program.h"

namespace bodies::testing {

// `bodies ARGS` (BODIES_EXE, set by CMake for every program test); `prefix` goes before the
// program on the shell's command line ("ulimit -f 64;", "VAR=1").
inline ProgramRun RunBodies(const std::string& args, const std::string& prefix = "") {
  return RunProgram(prefix + (prefix.empty() ? "" : " ") + BODIES_EXE + " " + args);
}

// A fresh, empty folder made by mkdtemp (unique even when two test runs share a machine), removed
// with everything in it when the object goes.
class UniqueFolder {
 public:
  UniqueFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "bodies_cli_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) ADD_FAILURE() << "mkdtemp failed: " << pattern;
    path_ = pattern;
  }
  ~UniqueFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  UniqueFolder(const UniqueFolder&) = delete;
  UniqueFolder& operator=(const UniqueFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& relative) const { return path_ / relative; }

 private:
  std::filesystem::path path_;
};

inline nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

inline void WriteJson(const std::filesystem::path& path, const nlohmann::json& json) {
  std::ofstream(path, std::ios::trunc) << json.dump(1);
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every path under `folder` (hidden ones too: a staging folder left behind), relative to it.
inline std::set<std::string> TreeOf(const std::filesystem::path& folder) {
  std::set<std::string> paths;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(folder, ec);
       it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
    paths.insert(std::filesystem::relative(it->path(), folder).string());
  return paths;
}

inline int LineCount(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

}  // namespace bodies::testing
