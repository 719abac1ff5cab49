#include "vision/static_background.h"

#include <algorithm>

#include "core/error.h"

namespace bodies {

void StaticBackground::Start(int width, int height, int frames) {
  BODIES_CHECK(width > 0 && height > 0 && frames > 0, "background of positive size");
  width_ = width;
  height_ = height;
  frames_ = frames;
  added_ = 0;
  samples_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                      static_cast<std::size_t>(frames),
                  0.0f);
  depth_m_ = Image<float>();
}

void StaticBackground::Add(const Image<std::uint16_t>& depth, double depth_scale) {
  BODIES_CHECK(depth.width() == width_ && depth.height() == height_, "sample of the wrong size");
  BODIES_CHECK(added_ < frames_, "more samples than Start() allowed");
  float* out = samples_.data() + static_cast<std::size_t>(added_) * depth.size();
  for (std::size_t i = 0; i < depth.size(); ++i)
    out[i] = static_cast<float>(depth.data()[i] * depth_scale);
  ++added_;
}

void StaticBackground::Finish() {
  depth_m_.Resize(width_, height_, 0.0f);
  const std::size_t pixels = depth_m_.size();
  std::vector<float> values;
  values.reserve(static_cast<std::size_t>(added_));
  for (std::size_t i = 0; i < pixels; ++i) {
    values.clear();
    for (int k = 0; k < added_; ++k) {
      const float z = samples_[static_cast<std::size_t>(k) * pixels + i];
      if (z > 0.0f) values.push_back(z);
    }
    if (values.empty() || 2 * values.size() < static_cast<std::size_t>(added_)) continue;
    // The value that kFarShare of the samples reach or exceed.
    const auto rank = static_cast<std::size_t>(
        std::min<double>(static_cast<double>(values.size()) - 1,
                         (1.0 - kFarShare) * static_cast<double>(values.size())));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank),
                     values.end());
    depth_m_.data()[i] = values[rank];
  }
  samples_.clear();
  samples_.shrink_to_fit();
}

}  // namespace bodies
