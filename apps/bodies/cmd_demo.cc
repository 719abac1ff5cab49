// bodies demo: the README's main job. Simulates a random subject of the embedded default model
// turning in front of a simulated Kinect v1, tracks its pose with the true shape held fixed, and
// reports the tracking error against the ground truth. It needs nothing downloaded. (The shape
// fit and its evaluation join it when the modelling stage lands.)

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/error.h"
#include "model/gltf_export.h"
#include "model/model_spec.h"
#include "pipeline/session.h"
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
    // Tracking with the true shape (bodies fit --track-only --shape-from gt), scored against gt.
    SequenceReader reader(sequence);
    ProgressBar track_bar("track", reader.num_frames());
    std::vector<double> errors_m;
    const auto track_start = std::chrono::steady_clock::now();
    TrackSequence(model, shape, reader, TrackingSessionOptions{}, [&](const TrackedFrame& frame) {
      const nlohmann::json& truth = gt["frames"][frame.index]["joints_camera"];
      for (std::size_t j = 0; j < frame.joints_camera.size(); ++j) {
        const nlohmann::json& p = truth[model.landmarks[j].name];
        const Eigen::Vector3d t(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
        errors_m.push_back((frame.joints_camera[j] - t).norm());
      }
      track_bar.Update(frame.index + 1);
    });
    track_bar.Finish();
    const double track_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - track_start).count();
    double mean = 0;
    for (const double e : errors_m) mean += e;
    mean /= static_cast<double>(std::max<std::size_t>(errors_m.size(), 1));
    std::sort(errors_m.begin(), errors_m.end());
    const double p95 = errors_m.empty() ? 0.0 : errors_m[(errors_m.size() * 95) / 100];
    std::printf(
        "Tracked %d frames with the true shape in %.1f s (%.1f frames/s): 3D error of the 15 "
        "tracker joints mean %.1f cm, 95th percentile %.1f cm.\n",
        reader.num_frames(), track_seconds, reader.num_frames() / std::max(track_seconds, 1e-9),
        100 * mean, 100 * p95);
    std::printf("Outputs in %s: sequence/ (bodies-seq/1 with gt/), subject.glb\n",
                args->out.c_str());
    std::printf(
        "The shape fit (bodies fit without --track-only) and bodies eval are not built yet; "
        "they will join this demo.\n");
  });
}

}  // namespace bodies::app
