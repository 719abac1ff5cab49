#include "io/sequence.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "bodies-seq/1";
constexpr const char* kInfoFile = "sequence.json";
// Largest zero-padding width a frame pattern may ask for (%0Nd); more is surely a typo.
constexpr int kMaxPatternWidth = 12;

std::string Join(const std::string& folder, const std::string& relative) {
  return (fs::path(folder) / relative).string();
}

// A frame pattern "PREFIX%dSUFFIX" or "PREFIX%0NdSUFFIX", split into its parts.
struct FramePattern {
  std::string prefix;
  int width = 0;
  std::string suffix;
};

bool ParsePattern(const std::string& pattern, FramePattern& out) {
  const auto percent = pattern.find('%');
  if (percent == std::string::npos) return false;
  std::size_t k = percent + 1;
  int width = 0;
  while (k < pattern.size() && pattern[k] >= '0' && pattern[k] <= '9') {
    width = width * 10 + (pattern[k] - '0');
    if (width > kMaxPatternWidth) return false;
    ++k;
  }
  if (k >= pattern.size() || pattern[k] != 'd') return false;
  out.prefix = pattern.substr(0, percent);
  out.width = width;
  out.suffix = pattern.substr(k + 1);
  return out.suffix.find('%') == std::string::npos;
}

const json& Require(const json& root, const char* key, const std::string& path) {
  const auto it = root.find(key);
  if (it == root.end()) ThrowInputError(path, std::string("missing key \"") + key + "\"");
  return *it;
}

double RequireNumber(const json& root, const char* key, const std::string& path) {
  const json& value = Require(root, key, path);
  if (!value.is_number()) ThrowInputError(path, std::string("\"") + key + "\" must be a number");
  return value.get<double>();
}

int RequireInt(const json& root, const char* key, const std::string& path) {
  const json& value = Require(root, key, path);
  if (!value.is_number_integer())
    ThrowInputError(path, std::string("\"") + key + "\" must be an integer");
  return value.get<int>();
}

// A string, or "" for null.
std::string OptionalString(const json& root, const char* key, const std::string& path) {
  const json& value = Require(root, key, path);
  if (value.is_null()) return {};
  if (!value.is_string())
    ThrowInputError(path, std::string("\"") + key + "\" must be a string or null");
  return value.get<std::string>();
}

void ReadBytes(const std::string& path, std::vector<unsigned char>& bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) ThrowInputError(path, "missing or unreadable frame");
  const std::streamsize size = in.tellg();
  in.seekg(0);
  bytes.resize(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size))
    ThrowInputError(path, "cannot read frame");
}

// Whether `bytes` start like a PNG but lack its end (the IEND chunk with its fixed CRC: 8 bytes
// that compressed data matches by chance with odds of 2^-64): a file cut short. libpng would
// report it on stderr before OpenCV returns its failure; found here it is one quiet InputError.
bool IsTruncatedPng(const std::vector<unsigned char>& bytes) {
  static constexpr unsigned char kSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr unsigned char kEnd[] = {'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  if (bytes.size() < sizeof(kSignature) ||
      !std::equal(std::begin(kSignature), std::end(kSignature), bytes.begin()))
    return false;
  return std::search(bytes.begin(), bytes.end(), std::begin(kEnd), std::end(kEnd)) == bytes.end();
}

void Decode(const std::string& path, const std::vector<unsigned char>& bytes, cv::Mat& decoded) {
  if (IsTruncatedPng(bytes))
    ThrowInputError(path, "truncated PNG (the file ends before its IEND chunk)");
  // imdecode(buf, flags, &dst) leaves dst unchanged on failure and cannot report it, so decode
  // into a new matrix: one allocation per frame, small next to the PNG decoding itself.
  bool ok = false;
  try {
    decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    ok = !decoded.empty();
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) ThrowInputError(path, "not a readable image");
}

void CheckSize(const std::string& path, const cv::Mat& image, const SequenceInfo& info) {
  if (image.cols != info.camera.width || image.rows != info.camera.height) {
    ThrowInputError(path, "frame is " + std::to_string(image.cols) + "x" +
                              std::to_string(image.rows) + ", sequence.json says " +
                              std::to_string(info.camera.width) + "x" +
                              std::to_string(info.camera.height));
  }
}

void WriteEncoded(const std::string& path, const cv::Mat& image,
                  std::vector<unsigned char>& encoded) {
  if (!cv::imencode(".png", image, encoded)) ThrowInputError(path, "PNG encoding failed");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(encoded.data()),
              static_cast<std::streamsize>(encoded.size()));
  });
}

void CreateFolderFor(const std::string& path) {
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  if (ec) ThrowInputError(path, "cannot create folder: " + ec.message());
}

}  // namespace

void SequenceInfo::Check(const std::string& source) const {
  if (!(fps > 0.0 && std::isfinite(fps))) ThrowInputError(source, "\"fps\" must be positive");
  if (!(depth_scale > 0.0 && std::isfinite(depth_scale))) {
    ThrowInputError(source, "\"depth_scale\" must be positive");
  }
  if (frames <= 0) ThrowInputError(source, "\"frames\" must be positive");
  camera.Check(source.c_str());
  FramePattern parsed;
  if (!ParsePattern(depth_pattern, parsed)) {
    ThrowInputError(source,
                    "\"depth\" pattern '" + depth_pattern + "' must contain one %d or %0Nd");
  }
  if (has_rgb() && !ParsePattern(rgb_pattern, parsed)) {
    ThrowInputError(source, "\"rgb\" pattern '" + rgb_pattern + "' must contain one %d or %0Nd");
  }
}

std::string FramePath(const std::string& folder, const std::string& pattern, int index) {
  FramePattern parsed;
  BODIES_CHECK(ParsePattern(pattern, parsed), "frame pattern not checked");
  std::string number = std::to_string(index);
  if (static_cast<int>(number.size()) < parsed.width) {
    number.insert(0, static_cast<std::size_t>(parsed.width) - number.size(), '0');
  }
  return Join(folder, parsed.prefix + number + parsed.suffix);
}

SequenceInfo ReadSequenceInfo(const std::string& folder) {
  const std::string path = Join(folder, kInfoFile);
  if (!std::filesystem::exists(path)) ThrowInputError(path, "missing (not a bodies-seq/1 folder?)");
  const json root = ReadJsonFile(path, "sequence description");
  if (!root.is_object()) ThrowInputError(path, "expected a JSON object");
  const json& format = Require(root, "format", path);
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    ThrowInputError(path, "\"format\" is " + format.dump() + ", expected \"" + kFormat + "\"");
  }
  SequenceInfo info;
  info.fps = RequireNumber(root, "fps", path);
  info.camera.width = RequireInt(root, "width", path);
  info.camera.height = RequireInt(root, "height", path);
  const json& intrinsics = Require(root, "intrinsics", path);
  if (!intrinsics.is_object()) ThrowInputError(path, "\"intrinsics\" must be an object");
  info.camera.fx = RequireNumber(intrinsics, "fx", path);
  info.camera.fy = RequireNumber(intrinsics, "fy", path);
  info.camera.cx = RequireNumber(intrinsics, "cx", path);
  info.camera.cy = RequireNumber(intrinsics, "cy", path);
  info.depth_scale = RequireNumber(root, "depth_scale", path);
  info.depth_pattern = OptionalString(root, "depth", path);
  info.rgb_pattern = OptionalString(root, "rgb", path);
  info.frames = RequireInt(root, "frames", path);
  info.landmarks = OptionalString(root, "landmarks", path);
  info.Check(path);
  return info;
}

SequenceReader::SequenceReader(const std::string& folder)
    : folder_(folder), info_(ReadSequenceInfo(folder)) {
  std::string first_missing_depth;
  std::string first_missing_rgb;
  for (int i = 0; i < info_.frames; ++i) {
    std::error_code ec;
    const std::string depth = FramePath(folder_, info_.depth_pattern, i);
    if (!fs::is_regular_file(depth, ec)) {
      if (missing_depth_++ == 0) first_missing_depth = depth;
    }
    if (info_.has_rgb()) {
      const std::string rgb = FramePath(folder_, info_.rgb_pattern, i);
      if (!fs::is_regular_file(rgb, ec)) {
        if (missing_rgb_++ == 0) first_missing_rgb = rgb;
      }
    }
  }
  const auto refuse = [&](const std::string& first, int missing) {
    ThrowInputError(first, "missing frame: " + std::to_string(missing) + " of the " +
                               std::to_string(info_.frames) +
                               " frames sequence.json names are missing (more than " +
                               std::to_string(kMaxUnreadableFramePercent) + " %)");
  };
  if (TooManyUnreadableFrames(missing_depth_, info_.frames))
    refuse(first_missing_depth, missing_depth_);
  if (TooManyUnreadableFrames(missing_rgb_, info_.frames)) refuse(first_missing_rgb, missing_rgb_);
  if (info_.has_landmarks()) landmarks_ = ReadLandmarksFile(Join(folder_, info_.landmarks));
}

void SequenceReader::ReadDepth(int index, Image<std::uint16_t>& depth) {
  BODIES_CHECK(index >= 0 && index < info_.frames, "frame index out of range");
  const std::string path = FramePath(folder_, info_.depth_pattern, index);
  ReadBytes(path, file_bytes_);
  Decode(path, file_bytes_, decoded_);
  if (decoded_.depth() != CV_16U || decoded_.channels() != 1) {
    ThrowInputError(path, "depth must be a 16-bit single-channel PNG (got " +
                              std::to_string(8 * decoded_.elemSize1()) + "-bit, " +
                              std::to_string(decoded_.channels()) + " channel(s))");
  }
  CheckSize(path, decoded_, info_);
  if (depth.width() != decoded_.cols || depth.height() != decoded_.rows) {
    depth.Resize(decoded_.cols, decoded_.rows);
  }
  for (int y = 0; y < decoded_.rows; ++y) {
    const auto* source = decoded_.ptr<std::uint16_t>(y);
    std::copy(source, source + decoded_.cols, depth.row(y));
  }
}

void SequenceReader::ReadRgb(int index, Image<Rgb8>& rgb) {
  BODIES_CHECK(info_.has_rgb(), "sequence has no RGB");
  BODIES_CHECK(index >= 0 && index < info_.frames, "frame index out of range");
  const std::string path = FramePath(folder_, info_.rgb_pattern, index);
  ReadBytes(path, file_bytes_);
  Decode(path, file_bytes_, decoded_);
  if (decoded_.depth() != CV_8U || decoded_.channels() != 3) {
    ThrowInputError(path, "RGB must be an 8-bit 3-channel PNG (got " +
                              std::to_string(8 * decoded_.elemSize1()) + "-bit, " +
                              std::to_string(decoded_.channels()) + " channel(s))");
  }
  CheckSize(path, decoded_, info_);
  if (rgb.width() != decoded_.cols || rgb.height() != decoded_.rows)
    rgb.Resize(decoded_.cols, decoded_.rows);
  for (int y = 0; y < decoded_.rows; ++y) {
    const auto* bgr = decoded_.ptr<std::uint8_t>(y);  // OpenCV stores blue first
    Rgb8* out = rgb.row(y);
    for (int x = 0; x < decoded_.cols; ++x) out[x] = {bgr[3 * x + 2], bgr[3 * x + 1], bgr[3 * x]};
  }
}

SequenceWriter::SequenceWriter(const std::string& folder, const SequenceInfo& info)
    : folder_(folder), info_(info) {
  const std::string path = Join(folder_, kInfoFile);
  info_.Check(path);
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) ThrowInputError(folder_, "cannot create folder: " + ec.message());
  CreateFolderFor(FramePath(folder_, info_.depth_pattern, 0));
  if (info_.has_rgb()) CreateFolderFor(FramePath(folder_, info_.rgb_pattern, 0));
  WriteInfo();
}

void SequenceWriter::Truncate(int frames) {
  BODIES_CHECK(frames >= 1 && frames <= info_.frames, "truncated frame count out of range");
  info_.frames = frames;
  WriteInfo();
}

void SequenceWriter::WriteInfo() const {
  const json root = {{"format", kFormat},
                     {"fps", info_.fps},
                     {"width", info_.camera.width},
                     {"height", info_.camera.height},
                     {"intrinsics",
                      {{"fx", info_.camera.fx},
                       {"fy", info_.camera.fy},
                       {"cx", info_.camera.cx},
                       {"cy", info_.camera.cy}}},
                     {"depth_scale", info_.depth_scale},
                     {"depth", info_.depth_pattern},
                     {"rgb", info_.has_rgb() ? json(info_.rgb_pattern) : json(nullptr)},
                     {"frames", info_.frames},
                     {"landmarks", info_.has_landmarks() ? json(info_.landmarks) : json(nullptr)}};
  WriteFileAtomically(Join(folder_, kInfoFile), root.dump(2) + "\n");
}

void SequenceWriter::WriteDepth(int index, const Image<std::uint16_t>& depth) {
  BODIES_CHECK(index >= 0 && index < info_.frames, "frame index out of range");
  BODIES_CHECK(depth.width() == info_.camera.width && depth.height() == info_.camera.height,
               "depth image size differs from the sequence's");
  // cv::Mat only views the pixels here: imencode reads them and never writes.
  const cv::Mat view(depth.height(), depth.width(), CV_16UC1,
                     const_cast<std::uint16_t*>(depth.data()));
  WriteEncoded(FramePath(folder_, info_.depth_pattern, index), view, encoded_);
}

void SequenceWriter::WriteRgb(int index, const Image<Rgb8>& rgb) {
  BODIES_CHECK(info_.has_rgb(), "sequence has no RGB");
  BODIES_CHECK(index >= 0 && index < info_.frames, "frame index out of range");
  BODIES_CHECK(rgb.width() == info_.camera.width && rgb.height() == info_.camera.height,
               "RGB image size differs from the sequence's");
  bgr_.create(rgb.height(), rgb.width(), CV_8UC3);
  for (int y = 0; y < rgb.height(); ++y) {
    const Rgb8* in = rgb.row(y);
    auto* out = bgr_.ptr<std::uint8_t>(y);
    for (int x = 0; x < rgb.width(); ++x) {
      out[3 * x] = in[x][2];
      out[3 * x + 1] = in[x][1];
      out[3 * x + 2] = in[x][0];
    }
  }
  WriteEncoded(FramePath(folder_, info_.rgb_pattern, index), bgr_, encoded_);
}

void SequenceWriter::WriteLandmarks(const LandmarksFile& landmarks) {
  BODIES_CHECK(info_.has_landmarks(), "sequence.json names no landmarks file");
  const std::string path = Join(folder_, info_.landmarks);
  CreateFolderFor(path);
  WriteLandmarksFile(path, landmarks);
}

}  // namespace bodies
