// track_table2: the paper's Table 2 (mean time per frame of each tracking stage, iterations per
// frame, frames per second) and the ablation of its Fig. 13 (the 3D joint error against ground
// truth with every term, and with the surface, contour, prior or smoothness term switched off),
// with and without landmarks. A program, not a test: speed is measured here, never asserted.
//
//   build/bench/track_table2 [--sequence SEQ] [--model SPEC] [--frames N] [--threads N]
//                            [--motion turn|walk|arms|bvh:FILE] [--seed N] [--prior FILE]
//                            [--prior-bvh DIR] [--ablation-frames N] [--no-ablation]
//
// Without --sequence it simulates a 640x480 Kinect v1 sequence (no RGB) into a temporary folder,
// with the MakeHuman model of $BODIES_SHARED_DIR/makehuman (the paper's 13,380-vertex mesh), or
// the embedded default model when that folder is missing. The subject's true shape (gt.json) is
// held fixed, as `bodies fit --track-only --shape-from gt` does. Times are means over the frames
// after the first (the first also searches the initial pose and fits the floor).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_file.h"
#include "core/parallel.h"
#include "model/model_spec.h"
#include "pipeline/evaluation.h"
#include "pipeline/prior_training.h"
#include "pipeline/session.h"
#include "sim/simulator.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

constexpr double kCentimetresPerMetre = 100.0;
constexpr double kMillisecondsPerSecond = 1000.0;
constexpr double kP95 = 95.0;

struct Args {
  std::string sequence;  // empty: simulate
  std::string model;     // empty: the sequence's gt model, else MakeHuman, else default
  int frames = 60;
  int ablation_frames = 0;  // 0: as many as --frames
  int threads = 0;
  std::string motion = "turn";
  std::uint64_t seed = 7;
  std::string prior_file;
  std::string prior_bvh;
  bool no_ablation = false;
};

std::string SharedDir() {
  if (const char* dir = std::getenv("BODIES_SHARED_DIR")) return dir;
  return BODIES_DEFAULT_SHARED_DIR;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A simulated sequence in a temporary folder, removed when this goes out of scope.
class TemporarySequence {
 public:
  TemporarySequence(const BodyModel& model, const std::string& spec, const Args& args)
      : folder_(fs::temp_directory_path() / ("bodies_track_table2_" + std::to_string(::getpid()))) {
    fs::remove_all(folder_);
    SimulatorOptions options;
    options.seed = args.seed;
    options.frames = args.frames;
    options.motion = args.motion;
    options.rgb = false;
    const auto start = std::chrono::steady_clock::now();
    SimulateSequence(model, spec, options, folder_.string());
    std::printf("simulated %d frames of '%s' (seed %llu, %dx%d) in %.1f s\n", args.frames,
                args.motion.c_str(), static_cast<unsigned long long>(args.seed),
                options.camera.width, options.camera.height, SecondsSince(start));
  }
  ~TemporarySequence() {
    std::error_code ec;
    fs::remove_all(folder_, ec);
  }
  TemporarySequence(const TemporarySequence&) = delete;
  TemporarySequence& operator=(const TemporarySequence&) = delete;
  std::string folder() const { return folder_.string(); }

 private:
  fs::path folder_;
};

// Per-frame means of one tracking run.
struct RunStats {
  int frames = 0;
  int timed_frames = 0;  // the frames after the first
  TrackerSummary mean;   // total_ms and iterations, mean over the timed frames
  // Per timed frame, each stage's time (ms): preprocess, IK, correspondences, solve, other,
  // the whole frame (PrintTable2's rows).
  std::vector<double> stage_ms[6];
  double wall_s = 0;                    // the whole run, reading the frames included
  int recoveries = 0;                   // frames re-tracked from hypotheses after a failure
  std::vector<double> joint_errors_cm;  // every frame and joint (empty without ground truth)
};

RunStats Track(const BodyModel& model, const Eigen::VectorXd& shape, const std::string& sequence,
               const nlohmann::json* gt, const TrackingSessionOptions& options,
               const PosePrior* prior) {
  SequenceReader reader(sequence);
  RunStats stats;
  double iterations = 0;
  const auto start = std::chrono::steady_clock::now();
  TrackSequence(
      model, shape, reader, options,
      [&](const TrackedFrame& frame) {
        ++stats.frames;
        const TrackerSummary& s = frame.summary;
        if (s.recovery_attempted) ++stats.recoveries;
        if (frame.index > 0) {
          ++stats.timed_frames;
          stats.mean.total_ms += s.total_ms;
          iterations += s.iterations;
          const double other =
              s.total_ms - s.preprocess_ms - s.ik_ms - s.correspondences_ms - s.solve_ms;
          const double times[6] = {s.preprocess_ms, s.ik_ms, s.correspondences_ms,
                                   s.solve_ms,      other,   s.total_ms};
          for (int k = 0; k < 6; ++k) stats.stage_ms[k].push_back(times[k]);
        }
        if (!gt) return;
        const nlohmann::json& joints = (*gt)["frames"][frame.index]["joints_camera"];
        for (std::size_t j = 0; j < model.landmarks.size(); ++j) {
          const auto truth = joints[model.landmarks[j].name].get<std::vector<double>>();
          const Eigen::Vector3d error =
              frame.joints_camera[j] - Eigen::Vector3d(truth[0], truth[1], truth[2]);
          stats.joint_errors_cm.push_back(kCentimetresPerMetre * error.norm());
        }
      },
      prior);
  stats.wall_s = SecondsSince(start);
  const double n = std::max(1, stats.timed_frames);
  stats.mean.total_ms /= n;
  stats.mean.iterations = static_cast<int>(std::lround(iterations / n));
  return stats;
}

void PrintTable2(const RunStats& run, const TrackerOptions& options, int threads) {
  const TrackerSummary& m = run.mean;
  std::printf("\nTable 2: ms per frame over %d frames (after the first), %s threads\n",
              run.timed_frames, threads > 0 ? std::to_string(threads).c_str() : "all");
  std::printf("%-44s %10s %8s %8s %8s %8s %9s\n", "stage", "iterations", "mean", "p50", "p99",
              "max", "paper ms");
  const std::string outer = std::to_string(options.outer_iterations);
  const char* rows[6][3] = {{"preprocess (points, normals, mask, contour)", "1", "24"},
                            {"IK with the 3D features", "1", "1"},
                            {"correspondences (point-to-plane + contour)", outer.c_str(), "3 + 26"},
                            {"IK with all energies", outer.c_str(), "27"},
                            {"other (recovery, book-keeping)", "-", "-"},
                            {"tracking per frame", "-", "279"}};
  for (int k = 0; k < 6; ++k) {
    const std::vector<double>& t = run.stage_ms[k];
    if (t.empty()) continue;
    std::printf("%-44s %10s %8.1f %8.1f %8.1f %8.1f %9s\n", rows[k][0], rows[k][1], Mean(t),
                Percentile(t, 50), Percentile(t, 99), *std::max_element(t.begin(), t.end()),
                rows[k][2]);
  }
  std::printf("frames re-tracked after a failure (in 'other'): %d of %d\n", run.recoveries,
              run.frames);
  std::printf("LM steps per frame (all solves): %d (paper: 24.1 IK + 3.5 x 10.4)\n", m.iterations);
  std::printf(
      "fps: %.2f from the tracking time, %.2f from the wall time (reading included); "
      "paper 3.5\n",
      kMillisecondsPerSecond / m.total_ms, run.frames / run.wall_s);
}

struct Ablation {
  const char* name;
  std::function<void(TrackerOptions&)> apply;
};

const std::vector<Ablation>& Ablations() {
  static const std::vector<Ablation> ablations = {
      {"all terms", [](TrackerOptions&) {}},
      {"no surface (Eq. 2)", [](TrackerOptions& o) { o.use_surface = false; }},
      {"no contour (Eq. 3)", [](TrackerOptions& o) { o.use_contour = false; }},
      {"no prior (Eq. 4-7)",
       [](TrackerOptions& o) {
         o.problem.prior.neutral_weight = 0;
         o.problem.prior.projection_weight = 0;
         o.problem.prior.deviation_weight = 0;
       }},
      {"no smoothness (Eq. 8)", [](TrackerOptions& o) { o.problem.smoothness.weight = 0; }},
  };
  return ablations;
}

void PrintAblationRow(const char* name, bool landmarks, const RunStats& run) {
  std::printf("%-24s %-9s %8.2f %8.2f %8.2f %10d %8.0f\n", name, landmarks ? "yes" : "no",
              Mean(run.joint_errors_cm), Percentile(run.joint_errors_cm, kP95),
              *std::max_element(run.joint_errors_cm.begin(), run.joint_errors_cm.end()),
              run.recoveries, run.mean.total_ms);
}

int Run(const Args& args) {
  if (args.frames < 1) ThrowInputError("--frames", "must be at least 1");
  if (args.threads < 0) ThrowInputError("--threads", "must be >= 0");
  if (args.ablation_frames < 0) ThrowInputError("--ablation-frames", "must be >= 0");
  const ThreadLimit thread_limit(args.threads);

  std::string spec = args.model;
  if (spec.empty() && !args.sequence.empty()) spec = ModelSpecFromGroundTruth(args.sequence);
  if (spec.empty()) {
    const fs::path makehuman = fs::path(SharedDir()) / "makehuman";
    spec = fs::is_directory(makehuman) ? "makehuman:" + makehuman.string() : "default";
  }
  auto start = std::chrono::steady_clock::now();
  const BodyModel model = LoadModel(spec);
  std::printf("model %s: %d vertices, %d pose parameters (loaded in %.1f s)\n", spec.c_str(),
              model.num_vertices(), model.pose_size(), SecondsSince(start));

  std::unique_ptr<TemporarySequence> simulated;
  if (args.sequence.empty()) simulated = std::make_unique<TemporarySequence>(model, spec, args);
  const std::string sequence = simulated ? simulated->folder() : args.sequence;

  const fs::path gt_path = fs::path(sequence) / "gt" / "gt.json";
  std::optional<nlohmann::json> gt;
  if (fs::exists(gt_path)) gt = ReadJsonFile(gt_path.string(), "ground truth");
  const Eigen::VectorXd shape =
      gt ? ShapeFromGroundTruth(model, sequence) : Eigen::VectorXd::Zero(model.num_shapes());

  std::optional<PosePrior> prior;
  if (!args.prior_file.empty()) {
    prior = PosePrior::Load(args.prior_file);
  } else if (!args.prior_bvh.empty()) {
    start = std::chrono::steady_clock::now();
    prior = TrainPriorFromBvh(model, args.prior_bvh);
    std::printf("trained the pose prior on %d poses (%d modes) in %.1f s\n",
                prior->training_poses(), prior->num_modes(), SecondsSince(start));
  }
  const PosePrior* prior_ptr = prior ? &*prior : nullptr;
  std::printf("pose prior: %s\n", prior ? prior->source().c_str() : "neutral (Eq. 7)");

  TrackingSessionOptions timed;
  timed.max_frames = args.frames;
  const RunStats reference = Track(model, shape, sequence, gt ? &*gt : nullptr, timed, prior_ptr);
  PrintTable2(reference, timed.tracker, args.threads);

  if (args.no_ablation) return 0;
  if (!gt) {
    std::printf("\nno %s: no ablation table (it needs ground truth)\n", gt_path.c_str());
    return 0;
  }
  const int ablation_frames = args.ablation_frames > 0 ? args.ablation_frames : args.frames;
  std::printf("\nFig. 13 ablation: 3D joint error (cm) over %d frames x %zu joints\n",
              std::min(ablation_frames, reference.frames), model.landmarks.size());
  std::printf("%-24s %-9s %8s %8s %8s %10s %8s\n", "terms", "landmarks", "mean", "p95", "max",
              "recoveries", "ms");
  for (const bool landmarks : {true, false}) {
    for (const Ablation& ablation : Ablations()) {
      TrackingSessionOptions options;
      options.use_landmarks = landmarks;
      options.max_frames = ablation_frames;
      ablation.apply(options.tracker);
      const bool reuse =
          landmarks && ablation_frames == args.frames && &ablation == &Ablations().front();
      const RunStats run =
          reuse ? reference : Track(model, shape, sequence, &*gt, options, prior_ptr);
      PrintAblationRow(ablation.name, landmarks, run);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace bodies

int main(int argc, char** argv) {
  bodies::Args args;
  CLI::App app("The paper's Table 2 (tracking time per stage) and Fig. 13 (term ablation)");
  app.add_option("--sequence", args.sequence, "bodies-seq/1 folder (default: simulate one)");
  app.add_option("--model", args.model, "Model SPEC (default: the sequence's, else MakeHuman)");
  app.add_option("--frames", args.frames, "Frames to simulate and track")->capture_default_str();
  app.add_option("--ablation-frames", args.ablation_frames,
                 "Frames of each ablation run (0 = --frames)")
      ->capture_default_str();
  app.add_option("--threads", args.threads, "Worker threads (0 = all)")->capture_default_str();
  app.add_option("--motion", args.motion, "Simulated motion")->capture_default_str();
  app.add_option("--seed", args.seed, "Simulation seed")->capture_default_str();
  app.add_option("--prior", args.prior_file, "Trained pose prior (bodies train-prior)");
  app.add_option("--prior-bvh", args.prior_bvh, "Train the pose prior from this BVH folder");
  app.add_flag("--no-ablation", args.no_ablation, "Print Table 2 only");
  CLI11_PARSE(app, argc, argv);
  try {
    return bodies::Run(args);
  } catch (const bodies::InputError& e) {
    std::fprintf(stderr, "track_table2: %s\n", e.what());
    return 2;
  }
}
