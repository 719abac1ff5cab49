// The per-frame tracker (pipeline/tracker.h) at 640x480 on the embedded default model: one
// TrackFrame (preprocessing, IK, 3 outer iterations) per benchmark iteration, cycling over a
// short simulated "arms" sequence, with 1 and 2 threads (the argument). Counters give the mean
// ms of each stage.
//   build/bench/track_bench [--benchmark_filter=...]
// Accuracy over a whole sequence is measured with `bodies fit --track-only` and gt.json instead.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/parallel.h"
#include "model/default_model.h"
#include "pipeline/session.h"
#include "sim/simulator.h"

namespace bodies {
namespace {

constexpr int kFrames = 10;
constexpr std::uint64_t kSeed = 7;

struct Sequence {
  SequenceInfo info;
  std::vector<Image<std::uint16_t>> depth;
  std::vector<FeatureObservations> features;
  Eigen::VectorXd shape;
};

const Sequence& Frames() {
  static const Sequence sequence = [] {
    namespace fs = std::filesystem;
    const fs::path dir =
        fs::temp_directory_path() / ("bodies_track_bench_" + std::to_string(::getpid()));
    SimulatorOptions options;
    options.seed = kSeed;
    options.frames = kFrames;
    options.motion = "arms";
    options.rgb = false;
    SimulateSequence(DefaultBodyModel(), "default", options, dir.string());
    Sequence s;
    SequenceReader reader(dir.string());
    s.info = reader.info();
    s.depth.resize(kFrames);
    for (int f = 0; f < kFrames; ++f) {
      reader.ReadDepth(f, s.depth[f]);
      s.features.push_back(FeaturesOfFrame(DefaultBodyModel(), reader.landmarks(), f));
    }
    s.shape = ShapeFromGroundTruth(DefaultBodyModel(), dir.string());
    fs::remove_all(dir);
    return s;
  }();
  return sequence;
}

void BM_TrackFrame(benchmark::State& state) {
  const ThreadLimit limit(static_cast<int>(state.range(0)));
  const Sequence& s = Frames();
  Tracker tracker(DefaultBodyModel(), s.shape);
  Eigen::VectorXd pose =
      tracker.InitialPose(s.depth[0], s.info.depth_scale, s.info.camera, &s.features[0]);
  pose = tracker.TrackFrame(s.depth[0], s.info.depth_scale, s.info.camera, &s.features[0], pose,
                            false);
  TrackerSummary sum;
  int frame = 1;
  for (auto _ : state) {
    pose = tracker.TrackFrame(s.depth[frame], s.info.depth_scale, s.info.camera, &s.features[frame],
                              pose, true);
    const TrackerSummary& t = tracker.summary();
    sum.preprocess_ms += t.preprocess_ms;
    sum.ik_ms += t.ik_ms;
    sum.correspondences_ms += t.correspondences_ms;
    sum.solve_ms += t.solve_ms;
    frame = frame + 1 < kFrames ? frame + 1 : 1;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["preprocess_ms"] = sum.preprocess_ms / n;
  state.counters["ik_ms"] = sum.ik_ms / n;
  state.counters["correspondences_ms"] = sum.correspondences_ms / n;
  state.counters["solve_ms"] = sum.solve_ms / n;
}
BENCHMARK(BM_TrackFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace bodies

BENCHMARK_MAIN();
