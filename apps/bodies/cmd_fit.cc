// bodies fit SEQ_DIR --out DIR [--model SPEC] [--basis NAME] [--reg l1|l2] [--mode online|offline]
//                    [--no-landmarks] [--threads N] [--config FILE] [--prior FILE]
//                    [--track-only [--shape-from gt|mean|RESULT]] [--overlays N] [--frames N]
//                    [--print-config]
//
// Tracks the sequence and fits the semantic shape (pipeline/fit_session.h), then writes DESIGN.md's
// outputs into DIR: result.json, body_rest.obj, body.glb (skinned, morph targets, the tracked
// motion), motion.bvh, tags.svg, texture.png + body_textured.obj/.mtl (with RGB), overlays/*.png
// (--overlays). Everything is written into a sibling staging folder renamed to DIR at the end, so
// a failure leaves no half-written result. A fit whose quality verdict (pipeline/fit_quality.h) is
// "failed" is a failure: nothing is written, exit 2. An unreadable frame is a lost frame with a
// warning (io/frame_loss.h). SIGINT or SIGTERM (core/interrupt.h) stops the fit after the frame at
// hand: the result of the frames done is written, marked "interrupted": true.
//
// --live [--device D] [--record SEQ] tracks a camera instead (capture/capture_session.h): a
// capture thread reads it at its own pace and the fit takes the newest frame, dropping those it
// had no time for; result.json's "live" counts them (captured, tracked, dropped).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "capture/capture_session.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/json_file.h"
#include "core/parallel.h"
#include "energy/pose_prior.h"
#include "io/frame_loss.h"
#include "io/tag_cloud.h"
#include "measure/measurements.h"
#include "model/bvh_export.h"
#include "model/gltf_export.h"
#include "model/mesh_export.h"
#include "model/model_spec.h"
#include "pipeline/evaluation.h"
#include "pipeline/fit_quality.h"
#include "pipeline/fit_session.h"
#include "pipeline/texture_baker.h"
#include "report/report_page.h"
#include "sim/simulator.h"
#include "vision/contour_overlay.h"

namespace bodies::app {
namespace {

namespace fs = std::filesystem;

nlohmann::json Vec3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A y-up world for the exported motion (glTF and BVH are y-up): y along the floor normal, z
// towards the camera, origin on the floor below the first frame's torso.
Eigen::Isometry3d WorldFromCamera(const BodyModel& model, const FitResult& fit) {
  const Eigen::Vector3d up = fit.floor_normal_in_camera.normalized();
  Eigen::Vector3d toward_camera = -Eigen::Vector3d::UnitZ();
  toward_camera = (toward_camera - toward_camera.dot(up) * up).normalized();
  Eigen::Matrix3d world_from_camera;
  world_from_camera.row(0) = up.cross(toward_camera).transpose();
  world_from_camera.row(1) = up.transpose();
  world_from_camera.row(2) = toward_camera.transpose();
  const int torso = std::max(model.FindLandmark("torso"), 0);
  const Eigen::Vector3d centre = fit.frames.front().joints_camera[static_cast<std::size_t>(torso)];
  const double height = fit.floor_found ? up.dot(centre) + fit.floor_offset : 1.0;
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = world_from_camera;
  transform.translation() = -(world_from_camera * (centre - height * up));
  return transform;
}

// The "shape" of a previous result (RESULT_DIR/result.json, or that file), read by blendshape
// name: InputError naming the file when it is not a bodies-result/1 of model `spec` in `model`'s
// basis, or its shape names an unknown blendshape or lacks one.
Eigen::VectorXd ShapeFromResult(const BodyModel& model, const std::string& spec,
                                const std::string& result) {
  std::error_code ec;
  const std::string path =
      fs::is_directory(result, ec) ? (fs::path(result) / "result.json").string() : result;
  const nlohmann::json json = ReadJsonFile(path, "result file");
  const auto string_member = [&](const char* key) {
    if (!json.is_object() || !json.contains(key) || !json[key].is_string())
      ThrowInputError(path, std::string("missing string \"") + key + "\"");
    return json[key].get<std::string>();
  };
  if (string_member("format") != "bodies-result/1")
    ThrowInputError(path, "not a bodies-result/1 file");
  const std::string result_model = string_member("model");
  if (result_model != spec)
    ThrowInputError(path, "was fitted with model '" + result_model + "', not '" + spec + "'");
  const std::string basis = string_member("basis");
  if (basis != model.basis_name)
    ThrowInputError(path, "was fitted in basis '" + basis + "', not '" + model.basis_name + "'");
  if (!json.contains("shape") || !json["shape"].is_object())
    ThrowInputError(path, "missing object \"shape\"");
  Eigen::VectorXd shape = Eigen::VectorXd::Zero(model.num_shapes());
  std::vector<bool> seen(static_cast<std::size_t>(model.num_shapes()), false);
  for (const auto& [name, value] : json["shape"].items()) {
    const int k = model.FindBlendshape(name);
    if (k < 0) ThrowInputError(path, "shape names unknown blendshape '" + name + "'");
    if (!value.is_number() || !std::isfinite(value.get<double>()))
      ThrowInputError(path, "shape weight of '" + name + "' is not a finite number");
    shape[k] = value.get<double>();
    seen[static_cast<std::size_t>(k)] = true;
  }
  for (int k = 0; k < model.num_shapes(); ++k) {
    if (!seen[static_cast<std::size_t>(k)])
      ThrowInputError(path, "shape lacks blendshape '" + model.blendshape_names[k] + "'");
  }
  return shape;
}

// The sentences joined by "; " (one line).
std::string JoinSentences(const std::vector<std::string>& sentences) {
  std::string text;
  for (const std::string& sentence : sentences) text += (text.empty() ? "" : "; ") + sentence;
  return text;
}

// Milliseconds by stage: the tracker's four, tracking as a whole, modelling, the total, and the
// depth frame's read when known (< 0: left out).
nlohmann::json StageTimesJson(double preprocess, double ik, double correspondences, double solve,
                              double tracking, double modeling, double total, double read = -1) {
  nlohmann::json times = {{"preprocess", preprocess},
                          {"ik", ik},
                          {"correspondences", correspondences},
                          {"solve", solve},
                          {"tracking", tracking},
                          {"modeling", modeling},
                          {"total", total}};
  if (read >= 0) times["read"] = read;
  return times;
}

// The distribution of the frames' whole times (FitFrame::total_ms, the last pass): a live
// session needs its worst frames, not only the mean.
nlohmann::json FrameTimesJson(const std::vector<FitFrame>& frames) {
  std::vector<double> ms;
  ms.reserve(frames.size());
  for (const FitFrame& frame : frames) ms.push_back(frame.total_ms);
  if (ms.empty()) return nullptr;
  return {{"mean", Mean(ms)},
          {"p50", Percentile(ms, 50)},
          {"p99", Percentile(ms, 99)},
          {"max", *std::max_element(ms.begin(), ms.end())}};
}

nlohmann::json QualityJson(const FitQuality& quality) {
  return {{"verdict", ToString(quality.verdict)},
          {"reasons", quality.reasons},
          {"frames", quality.frames},
          {"frames_tracked", quality.frames_tracked},
          {"frames_lost", quality.frames_lost},
          {"frames_unrecovered", quality.frames_unrecovered},
          {"frames_rejected", quality.frames_rejected},
          {"rejected_reasons", quality.rejected_reasons},
          {"explained_median", quality.explained_median},
          {"overlap_median", quality.overlap_median},
          {"frames_border_cut", quality.frames_border_cut}};
}

}  // namespace

void AddFitCommand(CLI::App& app) {
  auto request = std::make_shared<FitRequest>();
  auto print_config = std::make_shared<bool>(false);
  auto no_landmarks = std::make_shared<bool>(false);
  auto model = std::make_shared<ModelOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "Track a depth sequence and fit the body shape");
  // Not ->required(): --print-config needs neither.
  cmd->add_option("sequence", request->sequence, "Sequence folder (bodies-seq/1)");
  cmd->add_option("--out", request->out, "Output folder");
  AddModelOptions(*cmd, *model, /*with_shape=*/false);
  cmd->add_option("--reg", request->reg, "Shape regularisation: l1 (sparse, Eq. 16) or l2 (Eq. 15)")
      ->capture_default_str();
  cmd->add_option("--mode", request->mode,
                  "online (shape updated every frame) or offline (solve, re-track, repeat)")
      ->capture_default_str();
  cmd->add_flag("--track-only", request->track_only, "Track the pose only, with the shape fixed");
  cmd->add_option("--shape-from", request->shape_from,
                  "Fixed shape for --track-only: gt (SEQ/gt/gt.json, the default when it exists), "
                  "mean (the default otherwise), or a previous result (its folder or result.json)");
  cmd->add_flag("--no-landmarks", *no_landmarks, "Ignore the sequence's landmarks");
  cmd->add_option("--config", request->config,
                  "JSON file of energy weights and solver settings (see --print-config)");
  cmd->add_option("--prior", request->prior,
                  "Pose prior from `bodies train-prior` (default: the neutral prior, Eq. 7)");
  cmd->add_flag("--print-config", *print_config,
                "Print every setting with its default value as a config file, and exit");
  cmd->add_option("--overlays", request->overlays,
                  "Write contour overlays (paper Fig. 10) of N evenly spaced frames")
      ->capture_default_str();
  cmd->add_option("--frames", request->frames, "Use only the first N frames (0 = all)")
      ->capture_default_str();
  auto threads = std::make_shared<int>(0);
  cmd->add_option("--threads", *threads, "Worker threads (0 = all)")->capture_default_str();
  cmd->add_flag("--live", request->live,
                "Track a camera while it records (online; frames the fit has no time for are "
                "dropped and counted; --frames N: capture N frames)");
  cmd->add_option("--device", request->device, "--live: kinect (libfreenect), openni2 or FILE.oni")
      ->capture_default_str();
  cmd->add_option("--record", request->record, "--live: also record the frames captured into SEQ");
  cmd->callback([=] {
    if (*print_config) {
      std::printf("%s\n", FitConfigJson(FitSettings{}).dump(2).c_str());
      return;
    }
    if (*threads < 0) ThrowInputError("--threads", "must be >= 0");
    const ThreadLimit thread_limit(*threads);
    FitRequest r = *request;
    r.use_landmarks = !*no_landmarks;
    if (cmd->count("--model") > 0) r.model_spec = model->spec;
    r.basis = model->basis;
    r.threads = *threads;
    RunFit(r);
  });
}

FitReport RunFit(const FitRequest& request) {
  FitSettings settings;
  if (request.live && !request.sequence.empty())
    ThrowInputError(request.sequence, "--live tracks a camera, not a sequence folder");
  if (!request.live && !request.record.empty())
    ThrowInputError("--record", "records only with --live");
  if (request.live && request.mode == "offline")
    ThrowInputError("--live", "a live fit is online (there is no second pass over a camera)");
  if (!request.live && request.sequence.empty())
    ThrowInputError("fit", "the sequence folder is required");
  if (request.out.empty()) ThrowInputError("fit", "--out DIR is required");
  if (!request.config.empty()) LoadFitConfig(request.config, &settings);
  if (request.reg != "l1" && request.reg != "l2")
    ThrowInputError("--reg " + request.reg, "expected 'l1' or 'l2'");
  if (request.mode != "online" && request.mode != "offline")
    ThrowInputError("--mode " + request.mode, "expected 'online' or 'offline'");
  if (request.frames < 0) ThrowInputError("--frames", "must be >= 0");
  if (request.overlays < 0) ThrowInputError("--overlays", "must be >= 0");
  settings.modeler.solver.regularization =
      request.reg == "l1" ? ShapeRegularization::kL1 : ShapeRegularization::kL2;
  if (request.reg == "l2") settings.modeler.solver.method = ShapeSolverMethod::kProjectedSor;
  settings.fit.mode = request.mode == "online" ? FitMode::kOnline : FitMode::kOffline;
  // Replaces only a previous result (its result.json); a failure leaves nothing half written.
  StagedFolder output(request.out, "result.json");
  const fs::path& staging = output.path();

  std::optional<SequenceReader> reader;
  if (!request.live) reader.emplace(request.sequence);
  // The sequence's own model (gt.json "model") unless the request names one.
  std::string spec = request.model_spec;
  if (spec.empty()) {
    if (!request.live) spec = ModelSpecFromGroundTruth(request.sequence);
    if (spec.empty()) spec = "default";
  }
  // A camera that is not there fails before the model is made.
  std::unique_ptr<DepthSource> camera;
  if (request.live) camera = OpenDepthSource(request.device);
  const BodyModel model = LoadModel(spec, request.basis);
  std::unique_ptr<PosePrior> prior;
  if (!request.prior.empty()) prior = std::make_unique<PosePrior>(PosePrior::Load(request.prior));

  FitSessionOptions options;
  options.settings = settings;
  options.use_landmarks = request.use_landmarks;
  options.max_frames = request.frames;
  // --shape-from: gt when the sequence has gt/gt.json, else the mean shape; any other value is
  // a previous result of the same model and basis (tracking a person whose shape is known).
  std::string shape_from = request.shape_from;
  if (shape_from.empty())
    shape_from =
        !request.live && fs::exists(fs::path(request.sequence) / "gt" / "gt.json") ? "gt" : "mean";
  if (request.live && request.track_only && shape_from == "gt")
    ThrowInputError("--shape-from gt", "a camera has no ground truth (mean or a RESULT)");
  if (request.track_only) {
    if (shape_from == "gt")
      options.fixed_shape = ShapeFromGroundTruth(model, request.sequence);
    else if (shape_from == "mean")
      options.fixed_shape = Eigen::VectorXd::Zero(model.num_shapes());
    else
      options.fixed_shape = ShapeFromResult(model, spec, shape_from);
  }
  // Live: the capture thread starts once the model is ready.
  std::optional<LiveCapture> live;
  std::vector<int> live_indices;  // the capture's frame number of each frame tracked
  if (request.live) {
    LiveCaptureOptions live_options;
    live_options.max_frames = request.frames;
    live_options.record = request.record;
    live_options.stop_requested = [] { return InterruptRequested(); };
    live.emplace(*camera, live_options);
  }
  const SequenceInfo& info = reader ? reader->info() : live->info();
  const std::string source = reader ? request.sequence : live->name();
  const int count = reader ? (request.frames > 0 ? std::min(request.frames, reader->num_frames())
                                                 : reader->num_frames())
                           : request.frames;
  const int passes = settings.fit.mode == FitMode::kOffline && !request.track_only
                         ? settings.fit.offline_passes
                         : 1;
  ProgressBar bar("fit", count * passes);
  std::vector<int> overlay_frames;
  for (int k = 0; k < request.overlays; ++k)
    overlay_frames.push_back(static_cast<int>((static_cast<long>(k) * count) / request.overlays));

  if (!overlay_frames.empty()) fs::create_directories(staging / "overlays");
  options.stop_requested = [] { return InterruptRequested(); };
  // Offline, a later pass's overlay of a frame replaces the earlier pass's.
  int frames_done = 0;
  options.on_frame = [&](int pass, const FitFrame& fitted, const Tracker& tracker) {
    const int frame = fitted.index;
    if (live) live_indices.push_back(live->last_index());
    if (request.progress) bar.Update(pass * count + frame + 1);
    RaiseTestInterrupt(++frames_done);
    if (!fitted.read_error.empty() ||
        std::find(overlay_frames.begin(), overlay_frames.end(), frame) == overlay_frames.end())
      return;
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06d.png", frame);
    WriteOverlayPng((staging / "overlays" / name).string(),
                    RenderContourOverlay(tracker.points().depth_m(), tracker.depth_contour(),
                                         tracker.silhouette()));
  };
  FitResult fit;
  if (live) {
    try {
      fit = FitStream(
          model, info, source, [&](Image<std::uint16_t>& depth) { return live->Take(depth); },
          options, prior.get());
    } catch (...) {
      // The recording is whole whatever the fit made of it; the fit's error is the one reported.
      try {
        live->Finish();
      } catch (...) {
      }
      throw;
    }
    live->Finish();  // a camera failure is the error (InputError naming the camera)
  } else {
    fit = FitSequence(model, *reader, options, prior.get());
  }
  if (request.progress) bar.Finish();
  // A failed fit describes no person (a track on a chair): an error, and nothing written.
  const FitQuality quality = AssessFitQuality(fit.frames, /*shape_fitted=*/!request.track_only);
  if (quality.verdict == FitVerdict::kFailed)
    ThrowInputError(source, "the fit failed: " + JoinSentences(quality.reasons));
  // --- result.json ---
  BodyMeasurer measurer(model);
  const Measurements measurements = measurer.Measure(fit.shape);
  // A measurement whose site no frame showed is null, its reason in measurements_unavailable.
  nlohmann::json measurements_json = MeasurementsToJson(measurements);
  for (const auto& [name, reason] : fit.unavailable) measurements_json[name] = nullptr;
  nlohmann::json shape_json = nlohmann::json::object();
  for (int k = 0; k < model.num_shapes(); ++k) shape_json[model.blendshape_names[k]] = fit.shape[k];
  nlohmann::json frames = nlohmann::json::array();
  for (const FitFrame& frame : fit.frames) {
    nlohmann::json joints = nlohmann::json::object();
    for (std::size_t j = 0; j < model.landmarks.size(); ++j)
      joints[model.landmarks[j].name] = Vec3Json(frame.joints_camera[j]);
    const TrackerSummary& s = frame.summary;
    frames.push_back(
        {{"index", frame.index},
         {"joints_camera", joints},
         {"pose", std::vector<double>(frame.pose.data(), frame.pose.data() + frame.pose.size())},
         {"energy", s.energy},
         {"overlap", s.overlap},
         {"discrepancy_m", s.discrepancy_m},
         {"coverage", s.coverage},
         {"explained", s.explained},
         {"arm_found", s.arm_found},
         {"tracked", s.tracked()},
         {"reacquired", s.reacquired},
         {"used_for_shape", frame.used_for_shape},
         {"top_cut", frame.top_cut},
         {"border_cut", frame.border_cut},
         {"reason", frame.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(frame.reason)},
         {"recovery", s.recovery_attempted ? nlohmann::json{{"failure", s.failure_reason},
                                                            {"recovered", s.recovered}}
                                           : nlohmann::json(nullptr)},
         {"iterations", s.iterations},
         {"termination", ToString(s.termination)},
         {"read_error",
          frame.read_error.empty() ? nlohmann::json(nullptr) : nlohmann::json(frame.read_error)},
         {"landmarks_error", frame.landmarks_error.empty() ? nlohmann::json(nullptr)
                                                           : nlohmann::json(frame.landmarks_error)},
         {"ms", StageTimesJson(s.preprocess_ms, s.ik_ms, s.correspondences_ms, s.solve_ms,
                               s.total_ms, frame.modeling_ms, frame.total_ms, frame.read_ms)}});
  }
  nlohmann::json start_shape = nlohmann::json::object();
  for (int k = 0; k < model.num_shapes(); ++k)
    if (fit.start_shape[k] != 0) start_shape[model.blendshape_names[k]] = fit.start_shape[k];
  // Means per frame over the last pass, and the whole fit's wall time per frame processed.
  nlohmann::json timings =
      StageTimesJson(fit.preprocess_ms, fit.ik_ms, fit.correspondences_ms, fit.solve_ms,
                     fit.track_ms, fit.modeling_ms, 1000.0 * fit.seconds / fit.frames_processed);
  timings["frame"] = FrameTimesJson(fit.frames);
  nlohmann::json result = {
      {"format", "bodies-result/1"},
      {"interrupted", fit.interrupted},
      {"model", spec},
      {"basis", model.basis_name},
      {"reg", request.reg},
      {"mode", request.track_only ? "track-only" : request.mode},
      {"shape", shape_json},
      {"start_shape", start_shape},
      {"start_stature_m",
       fit.start_stature_m > 0 ? nlohmann::json(fit.start_stature_m) : nlohmann::json(nullptr)},
      {"measurements_cm", measurements_json},
      {"measurements_unavailable", fit.unavailable},
      {"frames", frames},
      {"frames_used_for_shape", fit.frames_used},
      {"frames_top_cut", fit.frames_top_cut},
      {"frames_unreadable", fit.frames_unreadable},
      // Frames whose pose is not the person's: nobody found, or tracking failed unrecovered
      // (quality.frames_lost counts only those whose mask the model does not explain either).
      {"frames_not_tracked", std::count_if(fit.frames.begin(), fit.frames.end(),
                                           [](const FitFrame& f) { return !f.summary.tracked(); })},
      {"warnings", fit.warnings},
      {"quality", QualityJson(quality)},
      {"passes", fit.passes},
      {"pass_changes", fit.pass_changes},
      {"timings_ms", timings},
      {"fps", fit.frames_processed / fit.seconds},
      {"options",
       {{"track_only", request.track_only},
        {"shape_from", request.track_only ? nlohmann::json(shape_from) : nullptr},
        {"landmarks", reader && options.use_landmarks && info.has_landmarks()},
        {"prior",
         request.prior.empty() ? nlohmann::json("neutral") : nlohmann::json(request.prior)},
        {"threads", request.threads},
        {"frames", count},
        {"settings", FitConfigJson(settings)}}}};

  // --- meshes, motion, tags, texture ---
  Skinner skinner(model);
  skinner.SetShape(fit.shape);
  WriteObj((staging / "body_rest.obj").string(), model, skinner.rest_vertices());
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(model, fit);
  const Eigen::Vector3d root_head = skinner.rest_joints().head<3>();
  GltfOptions gltf;
  gltf.fps = info.fps;
  if (live) {
    // The frames tracked, captured and dropped; the animation plays the tracked frames at the
    // pace they were captured.
    const FrameCounts counts = live->counts();
    result["live"] = {{"device", source},
                      {"captured", counts.pushed},
                      {"tracked", counts.taken},
                      {"dropped", counts.dropped},
                      {"capture_index", live_indices},
                      {"record", request.record.empty() ? nlohmann::json(nullptr)
                                                        : nlohmann::json(request.record)}};
    if (counts.pushed > 0) gltf.fps = info.fps * counts.taken / counts.pushed;
  }
  for (const FitFrame& frame : fit.frames)
    gltf.poses.push_back(PoseInCamera(frame.pose, world_from_camera, root_head));
  WriteBvh((staging / "motion.bvh").string(), model, fit.shape, gltf.poses, gltf.fps);
  std::vector<std::pair<std::string, double>> tags;
  for (int k = 0; k < model.num_shapes(); ++k)
    tags.emplace_back(model.blendshape_names[k], fit.shape[k]);
  WriteTagCloudSvg((staging / "tags.svg").string(), tags);
  bool textured = false;
  Image<Rgb8> texture;
  std::vector<std::string> warnings = fit.warnings;
  if (reader && info.has_rgb() && !model.corner_uvs.empty()) {
    TextureBaker baker(model, settings.texture);
    Image<Rgb8> rgb;
    // An unreadable RGB frame gives the texture nothing (io/frame_loss.h), with a warning.
    std::vector<std::string> rgb_errors;
    int rgb_frames = 0;
    for (std::size_t f = 0; f < fit.frames.size();
         f += static_cast<std::size_t>(settings.fit.texture_stride)) {
      if (!fit.frames[f].read_error.empty()) continue;  // a lost frame's pose is only interpolated
      ++rgb_frames;
      try {
        reader->ReadRgb(fit.frames[f].index, rgb);
      } catch (const InputError& e) {
        rgb_errors.emplace_back(e.what());
        continue;
      }
      skinner.SetPose(fit.frames[f].pose);
      baker.AddFrame(skinner, rgb, info.camera);
    }
    // The texture samples every texture_stride-th frame: unreadable ones count against the
    // sequence's frames, as the RGB files SequenceReader finds missing.
    const int unreadable = static_cast<int>(rgb_errors.size());
    const int sequence_frames = static_cast<int>(fit.frames.size());
    if (unreadable > 0 && TooManyUnreadableFrames(unreadable, sequence_frames)) {
      ThrowInputError(source, std::to_string(unreadable) + " RGB frames of the " +
                                  std::to_string(sequence_frames) + " are unreadable (more than " +
                                  std::to_string(kMaxUnreadableFramePercent) +
                                  " %): " + rgb_errors.front());
    }
    if (unreadable > 0) {
      warnings.push_back(std::to_string(unreadable) + " of the " + std::to_string(rgb_frames) +
                         " RGB frames of the texture could not be read and give it nothing: " +
                         rgb_errors.front());
    }
    texture = baker.Finish();
    WriteTexturedObj((staging / "body_textured.obj").string(), model, skinner.rest_vertices(),
                     texture, "texture.png");
    textured = true;
  }
  result["warnings"] = warnings;
  WriteFileAtomically((staging / "result.json").string(), result.dump(1) + "\n");

  // body.glb carries the texture (gltf_export.h), so it waits for the bake; report.html reads
  // every file above and, when SEQ has gt/gt.json, compares with the truth (report_page.h).
  if (textured) gltf.base_color_png = EncodeTexturePng(texture);
  WriteGlb((staging / "body.glb").string(), model, fit.shape, gltf);
  ReportOptions report_options;
  report_options.sequence = request.live ? request.record : request.sequence;
  report_options.name = request.out;
  WriteReportPage(staging.string(), (staging / "report.html").string(), report_options);

  output.Publish();
  if (fit.interrupted) {
    std::fprintf(stderr,
                 "bodies: %s: interrupted by %s after %zu of %d frames: %s holds the frames done "
                 "(\"interrupted\": true)\n",
                 source.c_str(), InterruptSignalName(), fit.frames.size(),
                 live ? live->counts().pushed : count, request.out.c_str());
  }
  for (const std::string& warning : warnings)
    std::fprintf(stderr, "bodies: warning: %s: %s\n", source.c_str(), warning.c_str());
  for (const std::string& reason : quality.reasons)
    std::fprintf(stderr, "bodies: warning: %s: %s\n", source.c_str(), reason.c_str());
  FitReport report;
  report.frames = static_cast<int>(fit.frames.size());
  report.interrupted = fit.interrupted;
  report.frames_used = fit.frames_used;
  report.fps = fit.frames_processed / fit.seconds;
  report.tracking_ms = fit.track_ms;
  report.modeling_ms = fit.modeling_ms;
  if (live) {
    const FrameCounts counts = live->counts();
    std::printf("%s: %d frames captured, %d tracked, %d dropped%s%s\n", source.c_str(),
                counts.pushed, counts.taken, counts.dropped,
                request.record.empty() ? "" : "; recorded into ", request.record.c_str());
  }
  std::printf("wrote %s: %d frames (%d used for the shape), %.1f fps%s; quality %s\n",
              request.out.c_str(), report.frames, fit.frames_used,
              fit.frames_processed / fit.seconds, textured ? ", textured" : "",
              quality.BriefReport().c_str());
  const auto cm = [&](const char* name, double value) {
    char text[32];
    if (fit.unavailable.count(name) != 0) return std::string("n/a");
    std::snprintf(text, sizeof(text), "%.1f", value);
    return std::string(text);
  };
  std::printf("  height %s  chest %s  waist %s  hips %s  thigh %s  upper arm %s cm\n",
              cm("height", measurements.height_cm).c_str(),
              cm("chest", measurements.chest_cm).c_str(),
              cm("waist", measurements.waist_cm).c_str(), cm("hips", measurements.hips_cm).c_str(),
              cm("thigh", measurements.thigh_cm).c_str(),
              cm("upper_arm", measurements.upper_arm_cm).c_str());
  for (const auto& [name, reason] : fit.unavailable)
    std::printf("  %s n/a: %s\n", name.c_str(), reason.c_str());
  return report;
}

}  // namespace bodies::app
