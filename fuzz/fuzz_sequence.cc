// sequence.json (io/sequence.h): ReadSequenceInfo and SequenceReader, with one valid 4x3 frame
// beside it so that an accepted description goes on to read its frames.

#include <opencv2/imgcodecs.hpp>

#include "fuzz/fuzz_files.h"
#include "io/sequence.h"

namespace {

void WriteFrames(const std::string& folder) {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000)), png);
  bodies::fuzz::WriteFile(folder + "/depth/000000.png",
                          {reinterpret_cast<const char*>(png.data()), png.size()});
  cv::imencode(".png", cv::Mat(3, 4, CV_8UC3, cv::Scalar(10, 20, 30)), png);
  bodies::fuzz::WriteFile(folder + "/rgb/000000.png",
                          {reinterpret_cast<const char*>(png.data()), png.size()});
  bodies::fuzz::WriteFile(folder + "/landmarks.json", R"({"format": "bodies-landmarks/1",
      "joints": ["head"], "frames": [{"index": 0, "positions": [[0, 0, 2]],
      "confidence": [1]}]})");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool frames_written = (WriteFrames("seq"), true);
  (void)frames_written;
  const std::string path =
      bodies::fuzz::WriteFile("seq/sequence.json", bodies::fuzz::AsText(data, size));
  const std::string folder = std::filesystem::path(path).parent_path().string();
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    bodies::SequenceReader reader(folder);
    bodies::Image<std::uint16_t> depth;
    bodies::Image<bodies::Rgb8> rgb;
    for (int i = 0; i < std::min(reader.num_frames(), 2); ++i) {
      reader.ReadDepth(i, depth);
      if (reader.info().has_rgb()) reader.ReadRgb(i, rgb);
    }
  });
  return 0;
}
