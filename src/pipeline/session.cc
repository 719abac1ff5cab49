#include "pipeline/session.h"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_file.h"
#include "pipeline/fit_session.h"

namespace bodies {
namespace {

nlohmann::json ReadGroundTruth(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, "cannot open");
  try {
    return nlohmann::json::parse(in, JsonDepthLimit(path));
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError(path, std::string("bad JSON: ") + e.what());
  }
}

std::string GroundTruthPath(const std::string& folder) {
  return (std::filesystem::path(folder) / "gt" / "gt.json").string();
}

}  // namespace

Eigen::VectorXd ShapeFromGroundTruth(const BodyModel& model, const std::string& sequence_folder) {
  const std::string path = GroundTruthPath(sequence_folder);
  const nlohmann::json gt = ReadGroundTruth(path);
  if (!gt.contains("shape") || !gt["shape"].is_object())
    ThrowInputError(path, "missing object \"shape\"");
  Eigen::VectorXd shape = Eigen::VectorXd::Zero(model.num_shapes());
  for (const auto& [name, value] : gt["shape"].items()) {
    const int k = model.FindBlendshape(name);
    if (k < 0) ThrowInputError(path, "shape names unknown blendshape '" + name + "'");
    if (!value.is_number() || !std::isfinite(value.get<double>()))
      ThrowInputError(path, "shape weight of '" + name + "' is not a finite number");
    shape[k] = value.get<double>();
  }
  return shape;
}

std::string ModelSpecFromGroundTruth(const std::string& sequence_folder) {
  const std::string path = GroundTruthPath(sequence_folder);
  if (!std::filesystem::exists(path)) return "";
  const nlohmann::json gt = ReadGroundTruth(path);
  if (!gt.contains("model") || !gt["model"].is_string())
    ThrowInputError(path, "missing string \"model\"");
  return gt["model"].get<std::string>();
}

FeatureObservations FeaturesOfFrame(const BodyModel& model, const LandmarksFile& landmarks,
                                    int index) {
  FeatureObservations features;
  features.positions_in_camera.assign(model.landmarks.size(), std::nullopt);
  features.confidence.assign(model.landmarks.size(), 0.0);
  const LandmarksFrame* frame = landmarks.FindFrame(index);
  if (!frame) return features;
  for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
    const int column = landmarks.FindJoint(model.landmarks[j].name);
    if (column < 0) continue;
    features.positions_in_camera[j] = frame->positions[column];
    features.confidence[j] = frame->confidence[column];
  }
  return features;
}

void TrackSequence(const BodyModel& model, const Eigen::VectorXd& shape, SequenceReader& reader,
                   const TrackingSessionOptions& options,
                   const std::function<void(const TrackedFrame&)>& on_frame,
                   const PosePrior* prior) {
  // The fit session with the shape held fixed (no modelling, no skeleton scaling).
  FitSessionOptions fit;
  fit.settings.tracker = options.tracker;
  fit.use_landmarks = options.use_landmarks;
  fit.max_frames = options.max_frames;
  fit.fixed_shape = shape.size() > 0 ? shape : Eigen::VectorXd::Zero(model.num_shapes());
  TrackedFrame tracked;
  fit.on_frame = [&](int, const FitFrame& frame, const Tracker&) {
    tracked.index = frame.index;
    tracked.pose = frame.pose;
    tracked.joints_camera = frame.joints_camera;
    tracked.summary = frame.summary;
    on_frame(tracked);
  };
  FitSequence(model, reader, fit, prior);
}

}  // namespace bodies
