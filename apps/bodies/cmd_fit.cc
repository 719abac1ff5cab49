// bodies fit SEQ_DIR --out DIR --track-only [--shape-from gt|mean] [--no-landmarks]
//                    [--model SPEC] [--basis NAME] [--threads N]
//
// Only the tracking half (--track-only: the shape held fixed) exists so far; the shape fit
// (Modeler) is not written yet.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "model/model_spec.h"
#include "pipeline/fit_settings.h"
#include "pipeline/session.h"

namespace bodies::app {
namespace {

nlohmann::json Vec3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void AddFitCommand(CLI::App& app) {
  struct Args {
    std::string sequence;
    std::string out;
    ModelOptions model;
    bool track_only = false;
    std::string shape_from = "gt";
    bool no_landmarks = false;
    int threads = 0;
    int frames = 0;
    std::string config;
    bool print_config = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("fit", "Track a depth sequence (and fit the body shape)");
  // Not ->required(): --print-config needs neither.
  cmd->add_option("sequence", args->sequence, "Sequence folder (bodies-seq/1)");
  cmd->add_option("--out", args->out, "Output folder");
  AddModelOptions(*cmd, args->model, /*with_shape=*/false);
  cmd->add_flag("--track-only", args->track_only, "Track the pose only, with the shape fixed");
  cmd->add_option("--shape-from", args->shape_from,
                  "Fixed shape for --track-only: gt (SEQ/gt/gt.json) or mean")
      ->capture_default_str();
  cmd->add_flag("--no-landmarks", args->no_landmarks, "Ignore the sequence's landmarks");
  cmd->add_option("--config", args->config,
                  "JSON file of energy weights and solver settings (see --print-config)");
  cmd->add_flag("--print-config", args->print_config,
                "Print every setting with its default value as a config file, and exit");
  cmd->add_option("--frames", args->frames, "Use only the first N frames (0 = all)")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all)")->capture_default_str();
  cmd->callback([args, cmd] {
    FitSettings settings;
    if (args->print_config) {
      std::printf("%s\n", FitConfigJson(settings).dump(2).c_str());
      return;
    }
    if (args->sequence.empty()) ThrowInputError("fit", "the sequence folder is required");
    if (args->out.empty()) ThrowInputError("fit", "--out DIR is required");
    if (!args->config.empty()) LoadFitConfig(args->config, &settings);
    if (!args->track_only) {
      ThrowInputError("fit", "only --track-only is implemented so far (the shape fit is not)");
    }
    if (args->shape_from != "gt" && args->shape_from != "mean") {
      ThrowInputError("--shape-from " + args->shape_from, "expected 'gt' or 'mean'");
    }
    if (args->threads < 0) ThrowInputError("--threads", "must be >= 0");
    const ThreadLimit thread_limit(args->threads);

    SequenceReader reader(args->sequence);
    // The sequence's own model (gt.json "model") unless --model says otherwise.
    std::string spec = args->model.spec;
    if (cmd->count("--model") == 0) {
      const std::string recorded = ModelSpecFromGroundTruth(args->sequence);
      if (!recorded.empty()) spec = recorded;
    }
    const BodyModel model = LoadModel(spec, args->model.basis);
    const Eigen::VectorXd shape = args->shape_from == "gt"
                                      ? ShapeFromGroundTruth(model, args->sequence)
                                      : Eigen::VectorXd::Zero(model.num_shapes());

    TrackingSessionOptions options;
    options.tracker = settings.tracker;
    options.use_landmarks = !args->no_landmarks;
    if (args->frames < 0) ThrowInputError("--frames", "must be >= 0");
    options.max_frames = args->frames;
    const int count =
        args->frames > 0 ? std::min(args->frames, reader.num_frames()) : reader.num_frames();
    nlohmann::json frames = nlohmann::json::array();
    std::map<std::string, double> stage_ms;
    ProgressBar bar("fit", count);
    const auto start = std::chrono::steady_clock::now();
    TrackSequence(model, shape, reader, options, [&](const TrackedFrame& frame) {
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
           {"recovery", s.recovery_attempted ? nlohmann::json{{"failure", s.failure_reason},
                                                              {"recovered", s.recovered}}
                                             : nlohmann::json(nullptr)},
           {"used_for_shape", false},
           {"reason", s.reliable ? nlohmann::json(nullptr) : nlohmann::json("overlap below 45 %")},
           {"iterations", s.iterations},
           {"termination", ToString(s.termination)}});
      stage_ms["preprocess"] += s.preprocess_ms;
      stage_ms["ik"] += s.ik_ms;
      stage_ms["correspondences"] += s.correspondences_ms;
      stage_ms["solve"] += s.solve_ms;
      stage_ms["total"] += s.total_ms;
      bar.Update(frame.index + 1);
    });
    bar.Finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json timings = nlohmann::json::object();
    for (const auto& [stage, ms] : stage_ms) timings[stage] = ms / count;

    nlohmann::json shape_json = nlohmann::json::object();
    for (int k = 0; k < model.num_shapes(); ++k) shape_json[model.blendshape_names[k]] = shape[k];
    const TrackerOptions& t = options.tracker;
    const nlohmann::json result = {
        {"format", "bodies-result/1"},
        {"model", spec},
        {"basis", model.basis_name},
        {"shape", shape_json},
        {"frames", frames},
        {"timings_ms", timings},
        {"fps", count / seconds},
        {"options",
         {{"track_only", true},
          {"shape_from", args->shape_from},
          {"landmarks", options.use_landmarks && reader.info().has_landmarks()},
          {"threads", args->threads},
          {"outer_iterations", t.outer_iterations},
          {"ik_iterations", t.ik_iterations},
          {"inner_iterations", t.inner_iterations},
          {"surface", t.use_surface},
          {"contour", t.use_contour},
          {"surface_weight", t.problem.surface.weight},
          {"contour_weight", t.problem.contour.weight},
          {"smoothness_weight", t.problem.smoothness.weight},
          {"neutral_prior_weight", t.problem.prior.neutral_weight},
          {"feature_schedule",
           {{"initial_weight", t.feature_schedule.initial_weight},
            {"decay", t.feature_schedule.decay},
            {"zero_from", t.feature_schedule.zero_from}}}}}};
    std::error_code ec;
    std::filesystem::create_directories(args->out, ec);
    if (ec) ThrowInputError(args->out, "cannot create folder: " + ec.message());
    const std::string path = (std::filesystem::path(args->out) / "result.json").string();
    WriteFileAtomically(path, result.dump(1) + "\n");
    std::printf("wrote %s (%d frames, %.1f fps)\n", path.c_str(), count, count / seconds);
  });
}

}  // namespace bodies::app
