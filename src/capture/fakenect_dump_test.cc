#include "capture/fakenect_dump.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "testing/input_error.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

std::vector<Image<std::uint16_t>> Frames(int count) {
  std::vector<Image<std::uint16_t>> frames;
  for (int f = 0; f < count; ++f)
    frames.emplace_back(kFakenectWidth, kFakenectHeight, static_cast<std::uint16_t>(800 + f));
  return frames;
}

TEST(FakenectDump, WrittenDumpListsEveryDepthFrame) {
  testing::TempFolder temp;
  const std::string dump = temp.File("dump");
  WriteFakenectDump(dump, Frames(3), 30);
  EXPECT_EQ(CheckFakenectDump(dump), 3);
  // Each file: the one-line PGM header, then the little-endian raw values.
  std::ifstream index(fs::path(dump) / "INDEX.txt");
  std::string first;
  std::getline(index, first);
  EXPECT_EQ(first, "d-1.000000-0.pgm");
  std::ifstream file(fs::path(dump) / first, std::ios::binary);
  std::string header;
  std::getline(file, header);
  EXPECT_EQ(header, "P5 640 480 65535");
  unsigned char pixel[2] = {};
  file.read(reinterpret_cast<char*>(pixel), 2);
  EXPECT_EQ(pixel[0] | (pixel[1] << 8), 800);
}

TEST(FakenectDump, MissingIndexNamesIt) {
  testing::TempFolder temp;
  EXPECT_NE(testing::ErrorOf([&] { CheckFakenectDump(temp.path().string()); }).find("INDEX.txt"),
            std::string::npos);
}

TEST(FakenectDump, MissingOrShortFrameFileIsNamed) {
  testing::TempFolder temp;
  const std::string dump = temp.File("dump");
  WriteFakenectDump(dump, Frames(2), 30);
  const fs::path second = fs::path(dump) / "d-1.033333-1.pgm";
  ASSERT_TRUE(fs::exists(second));
  fs::resize_file(second, 1000);
  EXPECT_NE(testing::ErrorOf([&] { CheckFakenectDump(dump); }).find("d-1.033333-1.pgm"),
            std::string::npos);
  fs::remove(second);
  EXPECT_NE(testing::ErrorOf([&] { CheckFakenectDump(dump); }).find("not readable"),
            std::string::npos);
}

TEST(FakenectDump, AnIndexWithoutDepthFramesIsBad) {
  testing::TempFolder temp;
  std::ofstream(temp.File("INDEX.txt")) << "\n";
  EXPECT_NE(
      testing::ErrorOf([&] { CheckFakenectDump(temp.path().string()); }).find("no depth frames"),
      std::string::npos);
  std::ofstream(temp.File("INDEX.txt")) << "garbage\n";
  EXPECT_NE(testing::ErrorOf([&] {
              CheckFakenectDump(temp.path().string());
            }).find("not a TYPE-TIME-TIMESTAMP"),
            std::string::npos);
}

}  // namespace
}  // namespace bodies
