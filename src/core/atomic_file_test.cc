#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>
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
  const auto dir =
      std::filesystem::temp_directory_path() / ("bodies_atomic_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WriteFileAtomically((dir / "a.txt").string(), std::string("hello"));
  EXPECT_EQ(ReadAll(dir / "a.txt"), "hello");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, FailedWriteKeepsOldFileAndRemovesTemporary) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("bodies_atomic_test2_" + std::to_string(::getpid()));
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
  std::filesystem::remove_all(dir);
}

// A stream that fails as on a full disk (errno ENOSPC): an OutputError (the CLI exits 1, not 2)
// naming the file and the system's reason, and no temporary left.
TEST(AtomicFile, FailedStreamIsAnOutputErrorWithTheSystemsReason) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("bodies_atomic_full_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "a.txt").string();
  try {
    WriteFileAtomically(path, [](std::ostream& out) {
      out << "partial";
      errno = ENOSPC;
      out.setstate(std::ios::badbit);
    });
    ADD_FAILURE() << "expected OutputError";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": write failed: No space left on device");
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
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

namespace bodies {
namespace {

TEST(StagedFolder, PublishesWholeReplacesOnlyAPreviousOutputAndCleansUpOnFailure) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("bodies_staged_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path out = root / "out";
  {
    StagedFolder staged(out.string(), "result.json");
    std::ofstream(staged.path() / "result.json") << "1";
    EXPECT_FALSE(fs::exists(out));  // nothing visible before Publish
    staged.Publish();
  }
  EXPECT_TRUE(fs::exists(out / "result.json"));
  {
    StagedFolder again(out.string(), "result.json");  // a previous result: replaceable
    std::ofstream(again.path() / "result.json") << "2";
    // Destroyed without Publish (a failure): the old result stays, the staging folder goes.
  }
  EXPECT_EQ(ReadAll(out / "result.json"), "1");
  EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 1);

  fs::create_directories(root / "mine");
  std::ofstream(root / "mine" / "notes.txt") << "keep";
  EXPECT_THROW(StagedFolder((root / "mine").string(), "result.json"), InputError);
  EXPECT_THROW(StagedFolder((root / "no" / "parent").string(), "result.json"), InputError);
  fs::remove_all(root);
}

}  // namespace
}  // namespace bodies
