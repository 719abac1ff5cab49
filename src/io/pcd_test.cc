#include "io/pcd.h"

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "testing/input_error.h"
#include "testing/shared_data.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

using testing::TempFolder;

using testing::ErrorOf;

// An organized cloud seen by a pinhole camera (fx, fy, cx, cy): a slanted plane 1-2 m away, with
// every 7th point missing (NaN) and a colour that encodes the pixel.
PointCloud PinholeCloud(int width, int height, double fx, double fy, double cx, double cy) {
  PointCloud cloud;
  cloud.width = width;
  cloud.height = height;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const double z = 1.0 + 0.5 * u / width + 0.5 * v / height;
      const bool missing = (v * width + u) % 7 == 3;
      cloud.points.push_back(missing ? Eigen::Vector3f::Constant(NAN)
                                     : Eigen::Vector3f(static_cast<float>((u - cx) * z / fx),
                                                       static_cast<float>((v - cy) * z / fy),
                                                       static_cast<float>(z)));
      cloud.colours.push_back({static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(v),
                               static_cast<std::uint8_t>(200 + (u + v) % 50)});
    }
  }
  return cloud;
}

TEST(Lzf, DecodesAHandWrittenStreamWithAnOverlappingMatch) {
  // Literal run "abc" (control 2), then a match of 6 bytes (control (6 - 2) << 5) starting 3 back
  // (offset byte 2): the match reads bytes it writes itself.
  const std::vector<std::uint8_t> stream = {0x02, 'a', 'b', 'c', 0x80, 0x02};
  std::vector<std::uint8_t> out;
  ASSERT_TRUE(LzfDecompress(stream.data(), stream.size(), 9, out));
  EXPECT_EQ(std::string(out.begin(), out.end()), "abcabcabc");
  // The same stream with the wrong expected size, and with a match reaching before the start.
  EXPECT_FALSE(LzfDecompress(stream.data(), stream.size(), 10, out));
  const std::vector<std::uint8_t> bad = {0x02, 'a', 'b', 'c', 0x80, 0x05};
  EXPECT_FALSE(LzfDecompress(bad.data(), bad.size(), 9, out));
}

TEST(Lzf, CompressRoundTripsRepetitiveAndRandomBytes) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> random(5000);
  for (std::uint8_t& b : random) b = static_cast<std::uint8_t>(rng());
  std::vector<std::uint8_t> repetitive;
  for (int k = 0; k < 20000; ++k) repetitive.push_back(static_cast<std::uint8_t>((k / 3) % 11));
  for (const auto* raw : {&random, &repetitive}) {
    const std::vector<std::uint8_t> packed = LzfCompress(*raw);
    std::vector<std::uint8_t> out;
    ASSERT_TRUE(LzfDecompress(packed.data(), packed.size(), raw->size(), out));
    EXPECT_EQ(out, *raw);
  }
  // Long runs use the extended length byte and shrink the data well below a tenth.
  EXPECT_LT(LzfCompress(repetitive).size(), repetitive.size() / 10);
}

TEST(Pcd, EachEncodingRoundTripsPointsNaNsAndColours) {
  TempFolder folder;
  const PointCloud cloud = PinholeCloud(16, 12, 525, 525, 7.5, 5.5);
  for (const PcdEncoding encoding :
       {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string path = folder.File("cloud.pcd");
    WritePcd(path, cloud, encoding);
    const PointCloud back = ReadPcd(path);
    ASSERT_EQ(back.width, 16);
    ASSERT_EQ(back.height, 12);
    ASSERT_EQ(back.points.size(), cloud.points.size());
    ASSERT_TRUE(back.has_colour());
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      if (std::isnan(cloud.points[i].z())) {
        EXPECT_TRUE(std::isnan(back.points[i].z())) << i;
      } else {
        EXPECT_EQ(back.points[i], cloud.points[i]) << i;
      }
      EXPECT_EQ(back.colours[i], cloud.colours[i]) << i;
    }
  }
}

TEST(Pcd, ReadsRgbaAsUnsignedAndSkipsOtherFields) {
  TempFolder folder;
  const std::string path = folder.File("rgba.pcd");
  std::ofstream(path) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgba curvature\n"
                         "SIZE 4 4 4 4 8\nTYPE F F F U F\nCOUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 2\n"
                         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
                         "0 0 1 4294901760 0.5\nnan nan nan 65280 0\n0.1 0.2 1.5 255 0\n"
                         "1 2 3 16777215 0\n";
  const PointCloud cloud = ReadPcd(path);
  ASSERT_EQ(cloud.points.size(), 4u);
  EXPECT_EQ(cloud.colours[0], (Rgb8{255, 0, 0}));  // 0xFFFF0000: alpha 255, red
  EXPECT_EQ(cloud.colours[1], (Rgb8{0, 255, 0}));
  EXPECT_EQ(cloud.colours[2], (Rgb8{0, 0, 255}));
  EXPECT_TRUE(std::isnan(cloud.points[1].x()));
  EXPECT_FLOAT_EQ(cloud.points[2].y(), 0.2f);
}

TEST(Pcd, BadFilesNameTheFileAndTheProblem) {
  TempFolder folder;
  EXPECT_NE(ErrorOf([&] { ReadPcd(folder.File("none.pcd")); }).find("none.pcd"), std::string::npos);
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\n";
  const auto error_of = [&](const std::string& text) {
    const std::string path = folder.File("bad.pcd");
    std::ofstream(path, std::ios::binary) << text;
    return ErrorOf([&] { ReadPcd(path); });
  };
  EXPECT_NE(error_of(header + "POINTS 5\nDATA ascii\n").find("POINTS 5 is not WIDTH x HEIGHT 4"),
            std::string::npos);
  EXPECT_NE(error_of(header + "DATA binary\n" + std::string(20, '\0')).find("20 bytes"),
            std::string::npos);
  const std::string ascii = error_of(header + "DATA ascii\n0 0 1\n0 0 1\n0 1\n0 0 1\n");
  EXPECT_NE(ascii.find("bad.pcd:10: 2 values, the fields need 3"), std::string::npos) << ascii;
  EXPECT_NE(error_of("FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n0 0\n")
                .find("no field 'z'"),
            std::string::npos);
  std::string corrupt = header + "DATA binary_compressed\n";
  corrupt += std::string("\x04\0\0\0\x30\0\0\0\x40\x01\x02\x03", 12);
  EXPECT_NE(error_of(corrupt).find("corrupt"), std::string::npos);
}

// A header claiming 10^10 points allocated them before the data was checked (out of memory), and
// COUNT 2000000000 overflowed int (UBSan); both were found by running fuzz/fuzz_pcd.cc on them.
TEST(Pcd, HeaderSizesBeyondTheDataAreInputErrors) {
  TempFolder folder;
  const auto error_of = [&](const std::string& text) {
    const std::string path = folder.File("huge.pcd");
    std::ofstream(path, std::ios::binary) << text;
    return ErrorOf([&] { ReadPcd(path); });
  };
  const std::string xyz = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  const std::string huge = xyz + "WIDTH 100000\nHEIGHT 100000\n";
  EXPECT_NE(error_of(huge + "DATA ascii\n1 2 3\n").find("too few for 10000000000 points"),
            std::string::npos);
  EXPECT_NE(error_of(huge + "DATA binary\n" + std::string(12, '\0')).find("too few for"),
            std::string::npos);
  const std::string wide =
      "FIELDS x y z w\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 2000000000\n"
      "WIDTH 2\nHEIGHT 2\n";
  EXPECT_NE(
      error_of(wide + "DATA ascii\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n").find("too short for one point"),
      std::string::npos);
  EXPECT_NE(error_of(wide + "DATA binary\n1 2 3\n").find("too few for 4 points of 8000000012"),
            std::string::npos);
  // 10^6 points claimed by 4 compressed bytes: more than LZF can expand them to.
  std::string compressed = xyz + "WIDTH 1000\nHEIGHT 1000\nDATA binary_compressed\n";
  compressed += std::string("\x04\0\0\0\x00\x1b\xb7\x00\x40\x01\x02\x03", 12);
  EXPECT_NE(error_of(compressed).find("corrupt"), std::string::npos);
}

TEST(Pcd, EstimateIntrinsicsRecoversThePinhole) {
  const PointCloud cloud = PinholeCloud(64, 48, 520.0, 530.0, 31.2, 23.7);
  const CloudIntrinsics k = EstimateIntrinsics(cloud, "cloud");
  // Float coordinates: the reprojection is exact to ~1e-4 px.
  EXPECT_NEAR(k.fx, 520.0, 0.01);
  EXPECT_NEAR(k.fy, 530.0, 0.01);
  EXPECT_NEAR(k.cx, 31.2, 0.001);
  EXPECT_NEAR(k.cy, 23.7, 0.001);
  EXPECT_LT(k.rms_px, 1e-3);
  EXPECT_EQ(k.points, 64 * 48 - 64 * 48 / 7 - 1);  // every 7th point (from index 3) missing
}

TEST(Pcd, CloudToDepthRoundsToUnitsAndZeroesMissingPoints) {
  const PointCloud cloud = PinholeCloud(8, 4, 525, 525, 3.5, 1.5);
  Image<std::uint16_t> depth;
  Image<Rgb8> rgb;
  CloudToDepth(cloud, 0.001, depth, &rgb);
  ASSERT_EQ(depth.width(), 8);
  EXPECT_EQ(depth(3, 0), 0);  // index 3 is missing
  EXPECT_EQ(depth(0, 0), 1000);
  EXPECT_EQ(depth(4, 2), static_cast<int>(std::lround(1000 * (1.0 + 0.25 + 0.25))));
  EXPECT_EQ(rgb(5, 2), (Rgb8{5, 2, 207}));
}

TEST(Pcd, SharedKinectCloudsGiveKinectIntrinsics) {
  BODIES_REQUIRE_SHARED(five, "realdepth/pcl_five_people/five_people.pcd");
  BODIES_REQUIRE_SHARED(head, "realdepth/pcl_person_head/person.pcd");
  const PointCloud people = ReadPcd(five);
  ASSERT_EQ(people.width, 640);
  ASSERT_EQ(people.height, 480);
  EXPECT_TRUE(people.has_colour());
  const CloudIntrinsics k = EstimateIntrinsics(people, five);
  // The README's numbers: 239075 finite points, fx = fy = 525, cx = 319.5, cy = 239.5.
  EXPECT_EQ(k.points, 239075);
  EXPECT_NEAR(k.fx, 525.0, 0.5);
  EXPECT_NEAR(k.fy, 525.0, 0.5);
  EXPECT_NEAR(k.cx, 319.5, 0.5);
  EXPECT_NEAR(k.cy, 239.5, 0.5);
  const PointCloud person = ReadPcd(head);
  EXPECT_FALSE(person.has_colour());
  const CloudIntrinsics h = EstimateIntrinsics(person, head);
  EXPECT_EQ(h.points, 242749);
  EXPECT_NEAR(h.fx, 525.0, 0.5);
  EXPECT_NEAR(h.cx, 319.5, 0.5);
}

}  // namespace
}  // namespace bodies
