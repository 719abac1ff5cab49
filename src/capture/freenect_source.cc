#include "capture/freenect_source.h"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "capture/fakenect_dump.h"
#include "capture/kinect_depth.h"
#include "core/error.h"

#ifdef BODIES_HAVE_FREENECT
#include <libfreenect.h>
#endif

namespace bodies {

#ifndef BODIES_HAVE_FREENECT

bool FreenectAvailable() { return false; }

std::unique_ptr<DepthSource> OpenFreenectSource() {
  ThrowInputError("kinect",
                  "this bodies was built without libfreenect (install libfreenect-dev "
                  "and rebuild: scripts/setup.sh)");
}

#else

namespace {

constexpr const char* kName = "kinect";
// How long Next() waits for a frame before it calls the camera stalled: a Kinect sends one
// every 33 ms, and libfreenect restarts a stream that stops in about a second.
constexpr double kFrameTimeoutS = 3.0;
constexpr int kLibusbInterrupted = -10;  // LIBUSB_ERROR_INTERRUPTED: a signal, not a failure

class FreenectSource final : public DepthSource {
 public:
  FreenectSource() {
    // The fake device exits the process on a bad dump: vet it before anything runs.
    const char* dump = std::getenv("FAKENECT_PATH");
    if (freenect_init(&context_, nullptr) < 0 || context_ == nullptr)
      ThrowInputError(kName, "libfreenect could not start (freenect_init failed: no USB?)");
    freenect_set_log_level(context_, FREENECT_LOG_FATAL);  // our one line, not libusb's
    freenect_select_subdevices(context_, FREENECT_DEVICE_CAMERA);
    // The fake device has no FREENECT_DEPTH_MM (fakenect_dump.h; asking it for one aborts);
    // a real one always has.
    fake_ = !HasDepthMode(FREENECT_DEPTH_MM);
    if (fake_) {
      if (dump == nullptr)
        Fail("libfreenect's fake device is loaded but FAKENECT_PATH names no dump folder");
      name_ = std::string("fakenect dump ") + dump;
      try {
        frames_left_ = CheckFakenectDump(dump);
      } catch (...) {
        Close();
        throw;
      }
    } else {
      name_ = "Kinect v1 (libfreenect)";
      if (freenect_num_devices(context_) <= 0)
        Fail(
            "no Kinect v1 found (libfreenect sees no device: is it plugged in, powered, and "
            "may this user open it?)");
    }
    if (freenect_open_device(context_, &device_, 0) < 0 || device_ == nullptr) {
      device_ = nullptr;
      Fail("the Kinect v1 could not be opened (in use by another program, or no access)");
    }
    const freenect_frame_mode mode = freenect_find_depth_mode(
        FREENECT_RESOLUTION_MEDIUM, fake_ ? FREENECT_DEPTH_11BIT : FREENECT_DEPTH_MM);
    if (!mode.is_valid || freenect_set_depth_mode(device_, mode) < 0)
      Fail("libfreenect refused the 640x480 depth mode");
    freenect_set_user(device_, this);
    freenect_set_depth_callback(device_, &FreenectSource::OnDepth);
    pixels_.resize(static_cast<std::size_t>(kFakenectWidth) * kFakenectHeight);
    if (freenect_start_depth(device_) < 0) Fail("libfreenect could not start the depth stream");
    info_.camera = KinectDepthCamera();
    info_.fps = 30;
    info_.depth_scale = 0.001;
  }
  ~FreenectSource() override { Close(); }
  FreenectSource(const FreenectSource&) = delete;
  FreenectSource& operator=(const FreenectSource&) = delete;

  const SequenceInfo& info() const override { return info_; }
  std::string name() const override { return name_; }

  bool Next(Image<std::uint16_t>& depth) override {
    if (frames_left_ == 0) return false;  // the dump's last frame was served
    frame_ready_ = false;
    const auto start = std::chrono::steady_clock::now();
    while (!frame_ready_) {
      timeval timeout{0, 100000};
      const int status = freenect_process_events_timeout(context_, &timeout);
      if (status < 0 && status != kLibusbInterrupted) {
        if (fake_) return false;
        ThrowInputError(name_, "the Kinect stopped sending (libfreenect error " +
                                   std::to_string(status) + "; unplugged?)");
      }
      const std::chrono::duration<double> waited = std::chrono::steady_clock::now() - start;
      if (!frame_ready_ && waited.count() > kFrameTimeoutS)
        ThrowInputError(name_, "no depth frame from the Kinect in 3 s");
    }
    depth.Resize(info_.camera.width, info_.camera.height);
    std::uint16_t* out = depth.data();
    if (fake_) {
      for (std::size_t k = 0; k < pixels_.size(); ++k) out[k] = KinectRawToMm(pixels_[k]);
    } else {
      std::memcpy(out, pixels_.data(), pixels_.size() * sizeof(std::uint16_t));
    }
    if (frames_left_ > 0) --frames_left_;
    return true;
  }

 private:
  static void OnDepth(freenect_device* device, void* pixels, std::uint32_t /*timestamp*/) {
    auto* self = static_cast<FreenectSource*>(freenect_get_user(device));
    std::memcpy(self->pixels_.data(), pixels, self->pixels_.size() * sizeof(std::uint16_t));
    self->frame_ready_ = true;
  }

  static bool HasDepthMode(freenect_depth_format format) {
    for (int k = 0; k < freenect_get_depth_mode_count(); ++k) {
      const freenect_frame_mode mode = freenect_get_depth_mode(k);
      if (mode.is_valid && mode.depth_format == format &&
          mode.resolution == FREENECT_RESOLUTION_MEDIUM)
        return true;
    }
    return false;
  }

  [[noreturn]] void Fail(const std::string& problem) {
    Close();
    ThrowInputError(kName, problem);
  }

  void Close() {
    if (device_ != nullptr) {
      freenect_stop_depth(device_);
      freenect_close_device(device_);
      device_ = nullptr;
    }
    if (context_ != nullptr) {
      freenect_shutdown(context_);
      context_ = nullptr;
    }
  }

  freenect_context* context_ = nullptr;
  freenect_device* device_ = nullptr;
  bool fake_ = false;
  int frames_left_ = -1;  // the fake device: depth frames of the dump still to serve
  bool frame_ready_ = false;
  std::vector<std::uint16_t> pixels_;  // the last frame as libfreenect sent it
  SequenceInfo info_;
  std::string name_;
};

}  // namespace

bool FreenectAvailable() { return true; }

std::unique_ptr<DepthSource> OpenFreenectSource() { return std::make_unique<FreenectSource>(); }

#endif

}  // namespace bodies
