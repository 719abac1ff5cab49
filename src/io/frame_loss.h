#pragma once

// A long recording survives a bad frame: a depth or RGB frame that is missing, truncated,
// corrupt, of the wrong size or type, and a malformed landmarks entry, are one lost frame (or
// one frame without landmarks) with a warning. A sequence is refused only when more than this
// share of its frames (or entries) is unreadable: then it is not the recording it says it is (a
// truncated copy, a wrong "width" in sequence.json, depth written as 8 bits).

namespace bodies {

inline constexpr int kMaxUnreadableFramePercent = 10;

// Whether `unreadable` of `total` is more than kMaxUnreadableFramePercent, in integers: 1 of 10
// is allowed, 2 of 10 are not.
inline bool TooManyUnreadableFrames(int unreadable, int total) {
  return 100L * unreadable > static_cast<long>(kMaxUnreadableFramePercent) * total;
}

}  // namespace bodies
