#pragma once

// PCL's PCD point cloud files (version 0.7; the format is described in PCL's
// doc/tutorials/content/pcd_file_format.rst), read and written without PCL:
//   a text header (FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA) and then
//   DATA ascii (one line per point), binary (packed point records, little-endian) or
//   binary_compressed (uint32 compressed size, uint32 raw size, then LZF-compressed bytes of the
//   fields one after the other: all x, then all y, ...).
// Only what a depth camera's cloud needs is kept: x y z (metres, NaN for no measurement) and the
// colour of an `rgb` (packed float) or `rgba` (uint32) field, 0x00RRGGBB. Other fields are
// skipped. An organized cloud (HEIGHT > 1) is an image: point (u, v) is index v * width + u.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"

namespace bodies {

struct PointCloud {
  int width = 0;
  int height = 0;                       // 1 for an unorganized cloud
  std::vector<Eigen::Vector3f> points;  // width * height, row-major; NaN where nothing was seen
  std::vector<Rgb8> colours;            // empty, or one per point

  bool organized() const { return height > 1; }
  bool has_colour() const { return !colours.empty(); }
};

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

// InputError naming `path` for a missing file, a header without the fields x y z, a size or type
// this reader does not know, a POINTS that differs from WIDTH * HEIGHT, or data that is short,
// corrupt or does not decompress to the header's size.
PointCloud ReadPcd(const std::string& path);

// Writes fields x y z (float) and, with colours, rgb (a packed float, as PCL writes it).
// Atomic (WriteFileAtomically); InputError naming `path` when it cannot be written.
void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding);

// LZF (liblzf's format, which PCD's binary_compressed uses). Decompress returns false for
// corrupt input or output that would not be exactly `raw_size` bytes.
bool LzfDecompress(const std::uint8_t* in, std::size_t in_size, std::size_t raw_size,
                   std::vector<std::uint8_t>& out);
std::vector<std::uint8_t> LzfCompress(const std::vector<std::uint8_t>& raw);

// Pinhole intrinsics fitted by least squares to an organized cloud's finite points:
// u = fx x / z + cx and v = fy y / z + cy, one linear fit per image axis.
struct CloudIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double rms_px = 0;  // root mean square reprojection residual over both axes
  int points = 0;     // finite points with z > 0 used
};
// InputError naming `source` when the cloud is not organized or too few points (or no spread in
// x / z or y / z) make the fit degenerate.
CloudIntrinsics EstimateIntrinsics(const PointCloud& cloud, const std::string& source);

// The cloud's z as a depth image in units of `depth_scale` metres (rounded; 0 for NaN, z <= 0 or
// beyond the 16-bit range), and its colours when it has them. Requires an organized cloud.
void CloudToDepth(const PointCloud& cloud, double depth_scale, Image<std::uint16_t>& depth,
                  Image<Rgb8>* rgb);

}  // namespace bodies
