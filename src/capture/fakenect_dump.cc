#include "capture/fakenect_dump.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// The payload bytes of a depth or RGB file after its header line (fakenect's memcpy size).
std::uintmax_t PayloadBytes(char type) {
  return type == 'd' ? std::uintmax_t{kFakenectWidth} * kFakenectHeight * 2
                     : std::uintmax_t{kFakenectWidth} * kFakenectHeight * 3;
}

}  // namespace

int CheckFakenectDump(const std::string& folder) {
  const std::string index_path = (fs::path(folder) / "INDEX.txt").string();
  std::ifstream index(index_path);
  if (!index) ThrowInputError(index_path, "no fakenect dump index (INDEX.txt) here");
  int depth_frames = 0;
  std::string line;
  long number = 0;
  while (std::getline(index, line)) {
    ++number;
    if (line.empty()) break;  // fakenect's end of the index
    char type = 0;
    double time = 0;
    unsigned timestamp = 0;
    if (std::sscanf(line.c_str(), "%c-%lf-%u", &type, &time, &timestamp) != 3 ||
        (type != 'd' && type != 'r' && type != 'a'))
      ThrowInputError(index_path, "'" + line + "' is not a TYPE-TIME-TIMESTAMP file name", number);
    const std::string path = (fs::path(folder) / line).string();
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) ThrowInputError(path, "listed in INDEX.txt but not readable");
    if (type == 'a') continue;  // any size: fakenect substitutes dummy values
    std::ifstream file(path, std::ios::binary);
    std::string header;
    std::getline(file, header);
    if (!file || header.size() > 64 || header.empty() || header[0] != 'P')
      ThrowInputError(path, "no one-line PGM/PPM header");
    if (size != header.size() + 1 + PayloadBytes(type)) {
      ThrowInputError(path, "holds " + std::to_string(size - header.size() - 1) +
                                " bytes of pixels, not the " + std::to_string(PayloadBytes(type)) +
                                " of a 640x480 " + (type == 'd' ? "depth" : "RGB") + " frame");
    }
    depth_frames += type == 'd';
  }
  if (depth_frames == 0) ThrowInputError(index_path, "the dump has no depth frames");
  return depth_frames;
}

void WriteFakenectDump(const std::string& folder, const std::vector<Image<std::uint16_t>>& raw,
                       double fps) {
  BODIES_CHECK(fps > 0, "dump fps must be positive");
  fs::create_directories(folder);
  std::string index;
  for (std::size_t f = 0; f < raw.size(); ++f) {
    const Image<std::uint16_t>& frame = raw[f];
    BODIES_CHECK(frame.width() == kFakenectWidth && frame.height() == kFakenectHeight,
                 "a fakenect depth frame is 640x480");
    // The clock starts at 1 s: fakenect skips its pacing while the previous time is 0.
    char name[64];
    std::snprintf(name, sizeof(name), "d-%.6f-%u.pgm", 1.0 + static_cast<double>(f) / fps,
                  static_cast<unsigned>(f));
    std::string bytes = "P5 640 480 65535\n";
    bytes.reserve(bytes.size() + frame.size() * 2);
    for (std::size_t k = 0; k < frame.size(); ++k) {
      const std::uint16_t value = frame.data()[k];
      bytes.push_back(static_cast<char>(value & 0xff));  // little endian, as the device sends
      bytes.push_back(static_cast<char>(value >> 8));
    }
    WriteFileAtomically((fs::path(folder) / name).string(), bytes);
    index += std::string(name) + "\n";
  }
  WriteFileAtomically((fs::path(folder) / "INDEX.txt").string(), index);
}

}  // namespace bodies
