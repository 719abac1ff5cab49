#include "capture/openni2_source.h"

#include <cmath>
#include <cstring>
#include <string>

#include "core/error.h"

#ifdef BODIES_HAVE_OPENNI2
#include <OpenNI.h>
#endif

namespace bodies {

#ifndef BODIES_HAVE_OPENNI2

bool OpenNI2Available() { return false; }

std::unique_ptr<DepthSource> OpenOpenNI2Source(const std::string& uri) {
  ThrowInputError(uri.empty() ? "openni2" : uri,
                  "this bodies was built without OpenNI2 (install libopenni2-dev and rebuild)");
}

#else

namespace {

// How long Next() waits for a frame: a camera sends one every 33 ms; a file that sends none
// for this long has ended (OpenNI2 does not say so otherwise with repeat off).
constexpr int kFrameTimeoutMs = 2000;

class OpenNI2Source final : public DepthSource {
 public:
  explicit OpenNI2Source(const std::string& uri) : uri_(uri.empty() ? "openni2" : uri) {
    if (openni::OpenNI::initialize() != openni::STATUS_OK) Fail("OpenNI2 did not start");
    initialized_ = true;
    const char* target = uri.empty() ? openni::ANY_DEVICE : uri.c_str();
    if (device_.open(target) != openni::STATUS_OK)
      Fail(uri.empty() ? "no OpenNI2 camera found" : "OpenNI2 cannot open it");
    if (device_.getSensorInfo(openni::SENSOR_DEPTH) == nullptr) Fail("no depth stream");
    if (depth_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK)
      Fail("the depth stream cannot be created");
    openni::PlaybackControl* playback = device_.getPlaybackControl();
    file_ = playback != nullptr;
    if (file_) {
      playback->setRepeatEnabled(false);
      frames_left_ = playback->getNumberOfFrames(depth_);
    } else {
      openni::VideoMode mode = depth_.getVideoMode();
      mode.setResolution(640, 480);
      mode.setFps(30);
      mode.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
      if (depth_.setVideoMode(mode) != openni::STATUS_OK) Fail("no 640x480 depth in mm");
    }
    const openni::VideoMode mode = depth_.getVideoMode();
    if (mode.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_1_MM)
      info_.depth_scale = 0.001;
    else if (mode.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_100_UM)
      info_.depth_scale = 0.0001;
    else
      Fail("the depth stream is not in millimetres or 100 micrometres");
    info_.camera.width = mode.getResolutionX();
    info_.camera.height = mode.getResolutionY();
    info_.fps = mode.getFps() > 0 ? mode.getFps() : 30;
    // Pinhole from the fields of view: f = (size / 2) / tan(fov / 2).
    const double hfov = depth_.getHorizontalFieldOfView();
    const double vfov = depth_.getVerticalFieldOfView();
    if (!(hfov > 0) || !(vfov > 0)) Fail("the depth stream reports no field of view");
    info_.camera.fx = 0.5 * info_.camera.width / std::tan(0.5 * hfov);
    info_.camera.fy = 0.5 * info_.camera.height / std::tan(0.5 * vfov);
    info_.camera.cx = 0.5 * info_.camera.width - 0.5;
    info_.camera.cy = 0.5 * info_.camera.height - 0.5;
    if (depth_.start() != openni::STATUS_OK) Fail("the depth stream does not start");
    started_ = true;
  }
  ~OpenNI2Source() override { Close(); }
  OpenNI2Source(const OpenNI2Source&) = delete;
  OpenNI2Source& operator=(const OpenNI2Source&) = delete;

  const SequenceInfo& info() const override { return info_; }
  std::string name() const override { return uri_; }

  bool Next(Image<std::uint16_t>& depth) override {
    if (file_ && frames_left_ <= 0) return false;
    openni::VideoStream* streams[] = {&depth_};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, kFrameTimeoutMs) !=
        openni::STATUS_OK) {
      if (file_) return false;
      ThrowInputError(uri_, "no depth frame from the camera in 2 s");
    }
    if (depth_.readFrame(&frame_) != openni::STATUS_OK || !frame_.isValid())
      ThrowInputError(uri_,
                      std::string("unreadable depth frame: ") + openni::OpenNI::getExtendedError());
    if (frame_.getWidth() != info_.camera.width || frame_.getHeight() != info_.camera.height)
      ThrowInputError(uri_, "a depth frame changed size");
    depth.Resize(info_.camera.width, info_.camera.height);
    const auto* pixels = static_cast<const std::uint8_t*>(frame_.getData());
    for (int y = 0; y < info_.camera.height; ++y) {
      std::memcpy(depth.row(y), pixels + static_cast<std::size_t>(y) * frame_.getStrideInBytes(),
                  static_cast<std::size_t>(info_.camera.width) * sizeof(std::uint16_t));
    }
    --frames_left_;
    return true;
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) {
    const std::string detail = openni::OpenNI::getExtendedError();
    Close();
    ThrowInputError(uri_, problem + (detail.empty() ? "" : " (" + OneLine(detail) + ")"));
  }

  // OpenNI2's extended error, on one line without its leading tab.
  static std::string OneLine(std::string text) {
    for (char& c : text)
      if (c == '\n' || c == '\r' || c == '\t') c = ' ';
    text.erase(0, text.find_first_not_of(' '));
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text;
  }

  void Close() {
    if (started_) depth_.stop();
    started_ = false;
    depth_.destroy();
    device_.close();
    if (initialized_) openni::OpenNI::shutdown();
    initialized_ = false;
  }

  std::string uri_;
  openni::Device device_;
  openni::VideoStream depth_;
  openni::VideoFrameRef frame_;
  bool initialized_ = false;
  bool started_ = false;
  bool file_ = false;
  int frames_left_ = 0;
  SequenceInfo info_;
};

}  // namespace

bool OpenNI2Available() { return true; }

std::unique_ptr<DepthSource> OpenOpenNI2Source(const std::string& uri) {
  return std::make_unique<OpenNI2Source>(uri);
}

#endif

}  // namespace bodies
