#include "io/bvh_reader.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "core/error.h"
#include "core/rotation.h"

namespace bodies {
namespace {

constexpr double kRadiansPerDegree = M_PI / 180.0;

// Whitespace-separated tokens with the line each starts on.
class Tokenizer {
 public:
  Tokenizer(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {}

  bool AtEnd() {
    SkipSpace();
    return position_ >= text_.size();
  }
  std::string_view Next(const char* expected) {
    if (AtEnd()) {
      token_line_ = line_;
      Fail(std::string("unexpected end of file, expected ") + expected);
    }
    const std::size_t start = position_;
    while (position_ < text_.size() && !IsSpace(text_[position_])) ++position_;
    token_line_ = line_;
    return std::string_view(text_).substr(start, position_ - start);
  }
  void Expect(std::string_view keyword) {
    const std::string want(keyword);
    const std::string_view got = Next(want.c_str());
    if (got != keyword) Fail("expected '" + want + "', got '" + std::string(got) + "'");
  }
  double Number(const char* what) {
    const std::string_view token = Next(what);
    double value = 0.0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(value)) {
      Fail(std::string("expected ") + what + ", got '" + std::string(token) + "'");
    }
    return value;
  }
  int Integer(const char* what) {
    const std::string_view token = Next(what);
    int value = 0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size()) {
      Fail(std::string("expected ") + what + ", got '" + std::string(token) + "'");
    }
    return value;
  }
  // Line of the token returned last, or the current line before any.
  long line() const { return token_line_; }
  long current_line() const { return line_; }
  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowInputError(path_, problem, token_line_);
  }

 private:
  static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void SkipSpace() {
    while (position_ < text_.size() && IsSpace(text_[position_])) {
      if (text_[position_] == '\n') ++line_;
      ++position_;
    }
  }
  std::string path_;
  std::string text_;
  std::size_t position_ = 0;
  long line_ = 1;
  long token_line_ = 1;
};

bool ParseChannel(std::string_view name, BvhChannel& channel) {
  static const std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [text, value] : kNames) {
    if (name == text) {
      channel = value;
      return true;
    }
  }
  return false;
}

bool IsRotation(BvhChannel c) {
  return c == BvhChannel::kXrotation || c == BvhChannel::kYrotation || c == BvhChannel::kZrotation;
}

int AxisOf(BvhChannel c) {
  switch (c) {
    case BvhChannel::kXposition:
    case BvhChannel::kXrotation:
      return 0;
    case BvhChannel::kYposition:
    case BvhChannel::kYrotation:
      return 1;
    case BvhChannel::kZposition:
    case BvhChannel::kZrotation:
      return 2;
  }
  return 0;
}

// Deepest joint nesting accepted. Skeletons nest a few tens of levels (CMU: 10, with fingers
// about 20); ParseJoint recurses once per level, so a file nesting 100,000 joints (3.5 MB) would
// overflow the stack instead of being reported.
constexpr int kMaxJointDepth = 1000;

// Parses "NAME { OFFSET x y z CHANNELS n ... children }" after ROOT / JOINT, or the body of an
// End Site, `depth` levels below the root; appends to clip.joints in parent-first order.
void ParseJoint(Tokenizer& tokens, BvhClip& clip, int parent, std::string name, bool end_site,
                int depth) {
  if (depth > kMaxJointDepth)
    tokens.Fail("joints nested deeper than " + std::to_string(kMaxJointDepth) + " levels");
  const int index = static_cast<int>(clip.joints.size());
  clip.joints.emplace_back();
  clip.joints[index].name = std::move(name);
  clip.joints[index].parent = parent;
  clip.joints[index].end_site = end_site;
  tokens.Expect("{");
  tokens.Expect("OFFSET");
  for (int axis = 0; axis < 3; ++axis)
    clip.joints[index].offset[axis] = tokens.Number("an OFFSET value");
  if (end_site) {
    tokens.Expect("}");
    return;
  }
  tokens.Expect("CHANNELS");
  const int count = tokens.Integer("a channel count");
  if (count < 0 || count > 6)
    tokens.Fail("channel count must be 0 to 6, got " + std::to_string(count));
  clip.joints[index].first_channel = clip.num_channels;
  for (int c = 0; c < count; ++c) {
    BvhChannel channel;
    const std::string_view text = tokens.Next("a channel name");
    if (!ParseChannel(text, channel)) tokens.Fail("unknown channel '" + std::string(text) + "'");
    clip.joints[index].channels.push_back(channel);
  }
  clip.num_channels += count;
  while (true) {
    const std::string_view keyword = tokens.Next("JOINT, End or '}'");
    if (keyword == "}") return;
    if (keyword == "JOINT") {
      ParseJoint(tokens, clip, index, std::string(tokens.Next("a joint name")), false, depth + 1);
    } else if (keyword == "End") {
      tokens.Expect("Site");
      ParseJoint(tokens, clip, index, clip.joints[index].name + "_end", true, depth + 1);
    } else {
      tokens.Fail("expected JOINT, End or '}', got '" + std::string(keyword) + "'");
    }
  }
}

}  // namespace

int BvhClip::Find(const std::string& name) const {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

Eigen::Matrix3d BvhClip::LocalRotation(int joint, int frame) const {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  if (frame < 0) return rotation;
  const BvhJoint& j = joints[joint];
  for (std::size_t c = 0; c < j.channels.size(); ++c) {
    if (!IsRotation(j.channels[c])) continue;
    rotation = rotation * ElementaryRotation(AxisOf(j.channels[c]),
                                             motion(frame, j.first_channel + static_cast<int>(c)));
  }
  return rotation;
}

Eigen::Vector3d BvhClip::LocalTranslation(int joint, int frame) const {
  const BvhJoint& j = joints[joint];
  Eigen::Vector3d translation = j.offset;
  if (frame < 0) return translation;
  for (std::size_t c = 0; c < j.channels.size(); ++c) {
    if (IsRotation(j.channels[c])) continue;
    translation[AxisOf(j.channels[c])] = motion(frame, j.first_channel + static_cast<int>(c));
  }
  return translation;
}

void BvhClip::WorldPose(int frame, std::vector<Eigen::Matrix3d>& rotations,
                        std::vector<Eigen::Vector3d>& positions) const {
  rotations.resize(joints.size());
  positions.resize(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const int parent = joints[j].parent;
    const Eigen::Matrix3d local = LocalRotation(static_cast<int>(j), frame);
    const Eigen::Vector3d translation = LocalTranslation(static_cast<int>(j), frame);
    if (parent < 0) {
      rotations[j] = local;
      positions[j] = translation;
    } else {
      rotations[j] = rotations[parent] * local;
      positions[j] = positions[parent] + rotations[parent] * translation;
    }
  }
}

BvhClip ReadBvh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "cannot open BVH file");
  std::ostringstream text;
  text << in.rdbuf();
  Tokenizer tokens(path, text.str());
  BvhClip clip;
  clip.source = path;
  tokens.Expect("HIERARCHY");
  tokens.Expect("ROOT");
  ParseJoint(tokens, clip, -1, std::string(tokens.Next("a root name")), false, 0);
  tokens.Expect("MOTION");
  tokens.Expect("Frames:");
  const int frames = tokens.Integer("a frame count");
  if (frames < 0) tokens.Fail("negative frame count");
  tokens.Expect("Frame");
  tokens.Expect("Time:");
  clip.frame_time_s = tokens.Number("a frame time");
  if (!(clip.frame_time_s > 0.0)) tokens.Fail("frame time must be positive");
  clip.motion.resize(frames, clip.num_channels);
  long previous_line = tokens.line();
  for (int f = 0; f < frames; ++f) {
    if (tokens.AtEnd()) {
      ThrowInputError(
          path, "header says " + std::to_string(frames) + " frames, file has " + std::to_string(f),
          tokens.current_line());
    }
    long frame_line = 0;
    for (int c = 0; c < clip.num_channels; ++c) {
      clip.motion(f, c) = tokens.Number("a channel value");
      if (c == 0) {
        frame_line = tokens.line();
        if (frame_line == previous_line) {
          ThrowInputError(path,
                          "frame has more values than the " + std::to_string(clip.num_channels) +
                              " channels the hierarchy declares",
                          frame_line);
        }
      }
      if (tokens.line() != frame_line) {
        ThrowInputError(path,
                        "frame has " + std::to_string(c) + " values, the hierarchy declares " +
                            std::to_string(clip.num_channels),
                        frame_line);
      }
    }
    previous_line = frame_line;
  }
  if (!tokens.AtEnd()) {
    tokens.Next("end of file");
    tokens.Fail("more motion values than " + std::to_string(frames) + " frames x " +
                std::to_string(clip.num_channels) + " channels");
  }
  for (BvhJoint& joint : clip.joints) {
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      if (IsRotation(joint.channels[c]))
        clip.motion.col(joint.first_channel + static_cast<int>(c)) *= kRadiansPerDegree;
    }
  }
  return clip;
}

}  // namespace bodies
