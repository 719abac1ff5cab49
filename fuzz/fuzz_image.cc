// The depth and colour image readers: io/realdepth.h ReadDepthPng16 and ReadRawDepth16, the
// frames of a sequence (io/sequence.h SequenceReader::ReadDepth / ReadRgb, 4x3 sequence.json)
// and the importer's colour frames (io/importers.h, format png with an rgb folder). The input is
// every one of those files.

#include <opencv2/imgcodecs.hpp>

#include "fuzz/fuzz_files.h"
#include "io/importers.h"
#include "io/realdepth.h"
#include "io/sequence.h"

namespace {

constexpr const char* kSequence = R"({"format": "bodies-seq/1", "fps": 30, "width": 4,
    "height": 3, "intrinsics": {"fx": 5, "fy": 5, "cx": 2, "cy": 1.5}, "depth_scale": 0.001,
    "depth": "depth/%06d.png", "rgb": "rgb/%06d.png", "frames": 1, "landmarks": null})";

void WriteFixture() {
  bodies::fuzz::WriteFile("seq/sequence.json", kSequence);
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000)), png);
  bodies::fuzz::WriteFile("import/depth/0.png",
                          {reinterpret_cast<const char*>(png.data()), png.size()});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool fixture_written = (WriteFixture(), true);
  (void)fixture_written;
  const std::string_view bytes = bodies::fuzz::AsText(data, size);
  const std::string png = bodies::fuzz::WriteFile("image.png", bytes);
  bodies::fuzz::WriteFile("seq/depth/000000.png", bytes);
  bodies::fuzz::WriteFile("seq/rgb/000000.png", bytes);
  bodies::fuzz::WriteFile("import/rgb/0.png", bytes);
  const std::filesystem::path& scratch = bodies::fuzz::ScratchFolder();

  bodies::Image<std::uint16_t> depth;
  bodies::Image<bodies::Rgb8> rgb;
  bodies::fuzz::ExpectOnlyInputErrors([&] { bodies::ReadDepthPng16(png, depth); });
  bodies::fuzz::ExpectOnlyInputErrors([&] { bodies::ReadRawDepth16(png, 4, 3, depth); });
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    bodies::SequenceReader reader((scratch / "seq").string());
    reader.ReadDepth(0, depth);
  });
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    bodies::SequenceReader reader((scratch / "seq").string());
    reader.ReadRgb(0, rgb);
  });
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    bodies::ImportOptions options;
    options.format = bodies::ImportFormat::kPng;
    options.source = (scratch / "import/depth").string();
    options.rgb_folder = (scratch / "import/rgb").string();
    bodies::ImportSequence(options, (scratch / "imported").string());
  });
  return 0;
}
