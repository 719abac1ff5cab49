#pragma once

// The static scene behind a moving person: per pixel, a high order statistic of the depths seen
// in frames sampled over the sequence. A person who walks or turns covers a pixel in few of the
// samples and the walls, floor and furniture behind them in the rest, so a pixel clearly nearer
// than this background belongs to something that moved (the person); furniture and walls never
// are. A person who stands still in every sample is part of this background: motion then says
// nothing, and the body's fit to each region decides (pipeline/person_finder.h).

#include <cstdint>
#include <vector>

#include "core/image.h"

namespace bodies {

class StaticBackground {
 public:
  // A pixel is in front of the background when nearer by more than this: above the Kinect v1
  // depth noise and quantization step at its 4.5 m range (about 3 cm and 6 cm), below the
  // distance of a person from the wall or furniture they stand in front of.
  static constexpr float kForegroundMarginM = 0.15f;
  // The background is the depth that this share of a pixel's valid samples reach or exceed
  // (0.25: a person may cover the pixel in up to three quarters of the samples).
  static constexpr double kFarShare = 0.25;

  // Starts collecting `frames` samples of width x height depth images.
  void Start(int width, int height, int frames);
  // Adds one sample (raw depth, metres = value * depth_scale); at most the `frames` of Start.
  void Add(const Image<std::uint16_t>& depth, double depth_scale);
  // Computes depth_m() from the samples and frees them. A pixel with data in fewer than half the
  // samples stays 0 (unknown).
  void Finish();

  int samples() const { return added_; }
  // Metres; 0 = unknown. Empty before Finish().
  const Image<float>& depth_m() const { return depth_m_; }

 private:
  int width_ = 0, height_ = 0, frames_ = 0, added_ = 0;
  std::vector<float> samples_;  // frame-major: samples_[k * width * height + pixel]
  Image<float> depth_m_;
};

}  // namespace bodies
