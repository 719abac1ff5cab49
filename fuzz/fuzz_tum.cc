// TUM RGB-D file lists (io/importers.h, format tum): the input up to its first NUL byte is
// depth.txt, the rest (when there is a NUL) rgb.txt; the folder holds a valid 4x3 depth frame
// d.png and colour frame c.png for the lists to name, so an accepted list is imported whole.

#include <opencv2/imgcodecs.hpp>

#include "fuzz/fuzz_files.h"
#include "io/importers.h"

namespace {

std::string WriteFrames() {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(3, 4, CV_16UC1, cv::Scalar(5000)), png);
  const std::string depth =
      bodies::fuzz::WriteFile("tum/d.png", {reinterpret_cast<const char*>(png.data()), png.size()});
  cv::imencode(".png", cv::Mat(3, 4, CV_8UC3, cv::Scalar(10, 20, 30)), png);
  bodies::fuzz::WriteFile("tum/c.png", {reinterpret_cast<const char*>(png.data()), png.size()});
  return std::filesystem::path(depth).parent_path().string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string folder = WriteFrames();
  const std::string_view text = bodies::fuzz::AsText(data, size);
  const std::size_t nul = text.find('\0');
  bodies::fuzz::WriteFile("tum/depth.txt", text.substr(0, nul));
  std::error_code ec;
  if (nul == std::string_view::npos) {
    std::filesystem::remove(folder + "/rgb.txt", ec);
  } else {
    bodies::fuzz::WriteFile("tum/rgb.txt", text.substr(nul + 1));
  }
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    bodies::ImportOptions options;
    options.format = bodies::ImportFormat::kTum;
    options.source = folder;
    bodies::ImportSequence(options, (bodies::fuzz::ScratchFolder() / "imported").string());
  });
  return 0;
}
