#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace bodies {
namespace {

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesContentAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "bodies_atomic_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WriteFileAtomically((dir / "a.txt").string(), std::string("hello"));
  EXPECT_EQ(ReadAll(dir / "a.txt"), "hello");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, FailedWriteKeepsOldFileAndRemovesTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "bodies_atomic_test2";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WriteFileAtomically((dir / "a.txt").string(), std::string("old"));
  EXPECT_THROW(WriteFileAtomically((dir / "a.txt").string(),
                                   [](std::ostream& out) {
                                     out << "partial";
                                     throw InputError("simulated failure");
                                   }),
               InputError);
  EXPECT_EQ(ReadAll(dir / "a.txt"), "old");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, MissingFolderIsAnInputErrorNamingThePath) {
  try {
    WriteFileAtomically("/nonexistent_bodies_dir/x.txt", std::string("x"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_bodies_dir/x.txt"), std::string::npos);
  }
}

}  // namespace
}  // namespace bodies
