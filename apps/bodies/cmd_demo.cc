// bodies demo: the README's main job. Simulates a random subject of the embedded default model
// turning in front of a simulated Kinect v1, fits its pose and shape (bodies fit), evaluates the
// fit against the ground truth (bodies eval) and prints the measurement table and the speed. It
// needs nothing downloaded.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "model/gltf_export.h"
#include "model/model_spec.h"
#include "pipeline/evaluation.h"
#include "sim/simulator.h"

namespace bodies::app {

void AddDemoCommand(CLI::App& app) {
  struct Args {
    std::string out = "bodies-demo";
    std::uint64_t seed = 1;
    int frames = 300;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Simulate a subject turning in front of a Kinect and report the truth");
  cmd->add_option("--out", args->out, "Folder for every output")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the subject, camera, scene and noise")
      ->capture_default_str();
  cmd->add_option("--frames", args->frames, "Frames to simulate")->capture_default_str();
  cmd->callback([args] {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(args->out, ec) && !fs::is_directory(args->out, ec)) {
      ThrowInputError(args->out, "exists and is not a folder");
    }
    fs::create_directories(args->out, ec);
    if (ec) ThrowInputError(args->out, "cannot create folder: " + ec.message());

    const BodyModel& model = LoadModel("default");
    SimulatorOptions sim;
    sim.seed = args->seed;
    sim.frames = args->frames;
    sim.motion = "turn";
    sim.subject.kind = "random";
    sim.subject.bumps = 6;  // truth outside the blendshape span, as in our accuracy evaluations
    const std::string sequence = (fs::path(args->out) / "sequence").string();
    std::printf(
        "bodies demo: simulating %d frames of a random subject (seed %llu) turning in front of a "
        "Kinect v1\n",
        args->frames, static_cast<unsigned long long>(args->seed));
    ProgressBar bar("simulate", args->frames);
    const auto start = std::chrono::steady_clock::now();
    SimulateSequence(model, "default", sim, sequence, [&bar](int done, int) { bar.Update(done); });
    bar.Finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    std::ifstream in(fs::path(sequence) / "gt" / "gt.json");
    const nlohmann::json gt = nlohmann::json::parse(in);
    Eigen::VectorXd shape(model.num_shapes());
    for (int k = 0; k < model.num_shapes(); ++k)
      shape[k] = gt["shape"][model.blendshape_names[k]].get<double>();
    const std::string glb = (fs::path(args->out) / "subject.glb").string();
    WriteGlb(glb, model, shape);

    std::printf("\nSubject (true blendshape weights above 0.05):\n");
    for (int k = 0; k < model.num_shapes(); ++k) {
      if (shape[k] > 0.05)
        std::printf("  %-28s %.2f\n", model.blendshape_names[k].c_str(), shape[k]);
    }
    std::printf("\n  %-10s %10s\n", "measure", "truth (cm)");
    for (const char* key : {"height", "chest", "waist", "hips", "thigh", "upper_arm"}) {
      std::printf("  %-10s %10.1f\n", key, gt["measurements_cm"][key].get<double>());
    }
    std::printf("\nSimulated %d frames in %.1f s (%.1f frames/s).\n", args->frames, seconds,
                args->frames / std::max(seconds, 1e-9));
    // The fit (bodies fit SEQ --out DIR), then its evaluation (bodies eval DIR SEQ).
    FitRequest fit;
    fit.sequence = sequence;
    fit.out = (fs::path(args->out) / "result").string();
    fit.model_spec = "default";
    std::printf("\nFitting pose and shape (online, L1) ...\n");
    const FitReport report = RunFit(fit);
    const Evaluation evaluation =
        Evaluate({EvaluateSequenceFolders(fit.out, sequence)}, EvaluationOptions{});
    WriteFileAtomically((fs::path(args->out) / "eval.json").string(),
                        EvaluationToJson(evaluation).dump(1) + "\n");
    const SequenceEvaluation& scored = evaluation.sequences.front();
    std::printf("\n  %-10s %10s %10s %10s\n", "measure", "truth", "fitted", "error (cm)");
    for (const MeasurementError& m : scored.measurements) {
      std::printf("  %-10s %10.1f %10.1f %+10.2f\n", m.name.c_str(), m.true_cm, m.fitted_cm,
                  m.error_cm);
    }
    std::printf(
        "\nTracking: 3D error of the 15 tracker joints mean %.1f cm, 95th percentile %.1f cm.\n",
        scored.joints.mean_cm, scored.joints.p95_cm);
    std::printf(
        "Speed: %.1f frames/s end to end (tracking %.0f ms, modelling %.1f ms per frame); %d of "
        "%d frames used for the shape.\n",
        report.fps, report.tracking_ms, report.modeling_ms, report.frames_used, report.frames);
    std::printf(
        "Outputs in %s: sequence/ (bodies-seq/1 with gt/), subject.glb (the truth), result/ "
        "(report.html to open in a browser, result.json, body_rest.obj, body.glb, motion.bvh, "
        "tags.svg, texture.png), eval.json\n",
        args->out.c_str());
  });
}

}  // namespace bodies::app
