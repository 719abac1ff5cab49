#pragma once

// A dense row-major image that owns its pixels. Reused across frames: Resize() only reallocates
// when the size grows, so per-frame code does not allocate.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/error.h"

namespace bodies {

// An 8-bit colour pixel: red, green, blue.
using Rgb8 = std::array<std::uint8_t, 3>;

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, T fill = T{}) { Resize(width, height, fill); }

  void Resize(int width, int height, T fill = T{}) {
    BODIES_CHECK(width >= 0 && height >= 0, "negative image size");
    width_ = width;
    height_ = height;
    pixels_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill);
  }
  void Fill(T value) { std::fill(pixels_.begin(), pixels_.end(), value); }

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t size() const { return pixels_.size(); }
  bool empty() const { return pixels_.empty(); }

  T& operator()(int x, int y) { return pixels_[Index(x, y)]; }
  const T& operator()(int x, int y) const { return pixels_[Index(x, y)]; }
  T* row(int y) { return pixels_.data() + static_cast<std::size_t>(y) * width_; }
  const T* row(int y) const { return pixels_.data() + static_cast<std::size_t>(y) * width_; }
  T* data() { return pixels_.data(); }
  const T* data() const { return pixels_.data(); }
  bool InBounds(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

 private:
  std::size_t Index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(x);
  }
  int width_ = 0;
  int height_ = 0;
  std::vector<T> pixels_;
};

}  // namespace bodies
