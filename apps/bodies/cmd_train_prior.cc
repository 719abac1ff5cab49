// bodies train-prior --bvh DIR --out FILE [--model SPEC] [--basis NAME] [--stride N]
//                    [--variance F] [--skip-bad]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/error.h"
#include "model/model_spec.h"
#include "pipeline/prior_training.h"

namespace bodies::app {
namespace {

constexpr double kDegreesPerRadian = 180.0 / M_PI;

}  // namespace

void AddTrainPriorCommand(CLI::App& app) {
  struct Args {
    ModelOptions model;
    std::string bvh;
    std::string out;
    PriorTrainingOptions training;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "train-prior",
      "Train the PCA pose prior (paper Sec. 2.5) from BVH motion capture. Mind the clips' "
      "licences: ../shared/mocap/bandai is non-commercial, so never ship a prior trained on it");
  AddModelOptions(*cmd, args->model, /*with_shape=*/false);
  cmd->add_option("--bvh", args->bvh, "Folder searched recursively for .bvh clips")->required();
  cmd->add_option("--out", args->out, "Prior file to write (bodies-pose-prior/1 JSON)")->required();
  cmd->add_option("--stride", args->training.frame_stride,
                  "Keep every N-th clip frame (4: 120 Hz captures to 30 Hz)")
      ->capture_default_str();
  cmd->add_option("--variance", args->training.pca.variance_fraction,
                  "Fraction of the variance the kept modes explain")
      ->capture_default_str();
  cmd->add_flag("--skip-bad", args->training.skip_bad_files,
                "Skip clips that cannot be read, with a warning, instead of failing");
  cmd->callback([args] {
    // Bad options or a folder without clips fail before the model loads (seconds for MakeHuman).
    if (args->training.frame_stride < 1) {
      ThrowInputError("--stride " + std::to_string(args->training.frame_stride),
                      "must be at least 1");
    }
    args->training.Check();
    FindBvhClips(args->bvh);
    const BodyModel model = LoadModel(args->model.spec, args->model.basis);
    const auto start = std::chrono::steady_clock::now();
    PriorTrainingSummary summary;
    ProgressBar bar("train-prior", 1, "clips");
    const PosePrior prior =
        TrainPriorFromBvh(model, args->bvh, args->training, &summary,
                          [&](int done, int clips) { bar.Update(done, clips); });
    bar.Finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    prior.Save(args->out);

    for (const std::string& problem : summary.skipped)
      std::fprintf(stderr, "bodies: warning: skipped %s\n", problem.c_str());
    std::printf("trained on %d poses from %zu clips (%zu skipped) in %.1f s\n", summary.poses,
                summary.clips.size(), summary.skipped.size(), seconds);
    // Cumulative explained fraction per mode: the trace of C is sum(kept) / explained_fraction.
    const double total = prior.variances().sum() / prior.explained_fraction();
    double cumulative = 0;
    std::printf("mode  std_deg  explained_%%\n");
    for (int m = 0; m < prior.num_modes(); ++m) {
      cumulative += prior.variances()[m];
      std::printf("%4d  %7.2f  %11.1f\n", m + 1,
                  std::sqrt(prior.variances()[m]) * kDegreesPerRadian, 100.0 * cumulative / total);
    }
    std::printf("%d modes explain %.1f %% of the variance of %d joint angles; wrote %s\n",
                prior.num_modes(), 100.0 * prior.explained_fraction(), prior.dimension(),
                args->out.c_str());
  });
}

}  // namespace bodies::app
