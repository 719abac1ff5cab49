#include "io/landmarks_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "io/frame_loss.h"

namespace bodies {
namespace {

using nlohmann::json;

// Same rules on read and write: counts match the joints, values finite, confidences in [0, 1].
void CheckFrame(const std::string& path, const LandmarksFrame& frame, std::size_t num_joints,
                int previous_index) {
  const std::string where = "frame " + std::to_string(frame.index) + ": ";
  if (frame.index < 0) ThrowInputError(path, where + "negative index");
  if (frame.index <= previous_index)
    ThrowInputError(path, where + "indices must be strictly ascending");
  if (frame.positions.size() != num_joints) {
    ThrowInputError(path, where + std::to_string(frame.positions.size()) + " positions for " +
                              std::to_string(num_joints) + " joints");
  }
  if (frame.confidence.size() != num_joints) {
    ThrowInputError(path, where + std::to_string(frame.confidence.size()) + " confidences for " +
                              std::to_string(num_joints) + " joints");
  }
  for (std::size_t j = 0; j < num_joints; ++j) {
    if (frame.positions[j] && !frame.positions[j]->allFinite()) {
      ThrowInputError(path, where + "non-finite position of joint " + std::to_string(j));
    }
    if (!(frame.confidence[j] >= 0.0 && frame.confidence[j] <= 1.0)) {
      ThrowInputError(path, where + "confidence of joint " + std::to_string(j) + " outside [0, 1]");
    }
  }
}

double NumberAt(const std::string& path, const std::string& where, const json& value) {
  if (!value.is_number()) ThrowInputError(path, where + ": expected a number, got " + value.dump());
  return value.get<double>();
}

LandmarksFrame ParseFrame(const std::string& path, const json& item, std::size_t position) {
  const std::string where = "frames[" + std::to_string(position) + "]";
  if (!item.is_object()) ThrowInputError(path, where + ": expected an object");
  LandmarksFrame frame;
  const auto index = item.find("index");
  if (index == item.end() || !index->is_number_integer()) {
    ThrowInputError(path, where + ": missing or non-integer \"index\"");
  }
  frame.index = index->get<int>();
  const auto positions = item.find("positions");
  if (positions == item.end() || !positions->is_array()) {
    ThrowInputError(path, where + ": missing \"positions\" array");
  }
  for (std::size_t j = 0; j < positions->size(); ++j) {
    const json& p = (*positions)[j];
    const std::string at = where + ".positions[" + std::to_string(j) + "]";
    if (p.is_null()) {
      frame.positions.emplace_back();
      continue;
    }
    if (!p.is_array() || p.size() != 3) ThrowInputError(path, at + ": expected [x, y, z] or null");
    frame.positions.emplace_back(Eigen::Vector3d(NumberAt(path, at, p[0]), NumberAt(path, at, p[1]),
                                                 NumberAt(path, at, p[2])));
  }
  const auto confidence = item.find("confidence");
  if (confidence == item.end() || !confidence->is_array()) {
    ThrowInputError(path, where + ": missing \"confidence\" array");
  }
  for (std::size_t j = 0; j < confidence->size(); ++j) {
    frame.confidence.push_back(
        NumberAt(path, where + ".confidence[" + std::to_string(j) + "]", (*confidence)[j]));
  }
  return frame;
}

}  // namespace

int LandmarksFile::FindJoint(const std::string& name) const {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j] == name) return static_cast<int>(j);
  }
  return -1;
}

const LandmarksFrame* LandmarksFile::FindFrame(int index) const {
  // Frames are ascending by index (checked on read and write): binary search.
  const auto it = std::lower_bound(frames.begin(), frames.end(), index,
                                   [](const LandmarksFrame& f, int i) { return f.index < i; });
  return (it != frames.end() && it->index == index) ? &*it : nullptr;
}

LandmarksFile ReadLandmarksFile(const std::string& path) {
  const json root = ReadJsonFile(path, "landmarks file");
  if (!root.is_object()) ThrowInputError(path, "expected a JSON object");
  LandmarksFile file;
  const auto joints = root.find("joints");
  if (joints == root.end() || !joints->is_array())
    ThrowInputError(path, "missing \"joints\" array");
  for (const json& name : *joints) {
    if (!name.is_string()) ThrowInputError(path, "joint names must be strings, got " + name.dump());
    file.joints.push_back(name.get<std::string>());
  }
  const auto frames = root.find("frames");
  if (frames == root.end() || !frames->is_array())
    ThrowInputError(path, "missing \"frames\" array");
  int previous_index = -1;
  for (std::size_t k = 0; k < frames->size(); ++k) {
    const json& item = (*frames)[k];
    try {
      LandmarksFrame frame = ParseFrame(path, item, k);
      CheckFrame(path, frame, file.joints.size(), previous_index);
      previous_index = frame.index;
      file.frames.push_back(std::move(frame));
    } catch (const InputError& e) {
      SkippedLandmarksFrame skipped;
      if (item.is_object() && item.contains("index") && item["index"].is_number_integer())
        skipped.index = item["index"].get<int>();
      skipped.problem = e.what();
      file.skipped.push_back(std::move(skipped));
    }
  }
  if (!file.skipped.empty() && TooManyUnreadableFrames(static_cast<int>(file.skipped.size()),
                                                       static_cast<int>(frames->size()))) {
    throw InputError(file.skipped.front().problem + " (and " +
                     std::to_string(file.skipped.size() - 1) + " more of the " +
                     std::to_string(frames->size()) + " frame entries malformed)");
  }
  return file;
}

void WriteLandmarksFile(const std::string& path, const LandmarksFile& landmarks) {
  json frames = json::array();
  int previous_index = -1;
  for (const LandmarksFrame& frame : landmarks.frames) {
    CheckFrame(path, frame, landmarks.joints.size(), previous_index);
    previous_index = frame.index;
    json positions = json::array();
    for (const auto& p : frame.positions) {
      positions.push_back(p ? json::array({p->x(), p->y(), p->z()}) : json(nullptr));
    }
    frames.push_back(
        {{"index", frame.index}, {"positions", positions}, {"confidence", frame.confidence}});
  }
  const json root = {{"joints", landmarks.joints}, {"frames", frames}};
  WriteFileAtomically(path, root.dump() + "\n");
}

}  // namespace bodies
