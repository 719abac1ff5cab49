// Why a depth-only frame went wrong: at each chosen frame of a simulated sequence, scores the
// TRUE pose (gt/gt.json) and the pose a `bodies fit` result holds (depth discrepancy, explained
// and covered fractions of the person mask, with the tracker's failure tests), and tracks the
// frame once from each of them (no smoothness, no features) to show where the energies lead.
//
// Usage: track_probe SEQ RESULT_JSON --frames A,B,... [--model SPEC] [--basis NAME]
//                    [--config FILE] [--prior FILE]
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "energy/pose_prior.h"
#include "io/sequence.h"
#include "model/model_spec.h"
#include "pipeline/fit_settings.h"
#include "pipeline/session.h"
#include "pipeline/tracker.h"
#include "sim/motion.h"

namespace {

Eigen::VectorXd PoseOf(const nlohmann::json& frame) {
  const std::vector<double> values = frame["pose"];
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

// Mean distance (cm) between the model's landmarks at two poses; `worst` names the farthest.
double LandmarkError(bodies::Skinner& skinner, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                     std::string* worst = nullptr) {
  Eigen::VectorXd pa, pb;
  skinner.SetPose(a);
  skinner.LandmarkJacobians(pa, nullptr, nullptr);
  skinner.SetPose(b);
  skinner.LandmarkJacobians(pb, nullptr, nullptr);
  double sum = 0;
  const Eigen::Index count = pa.size() / 3;
  double farthest = -1;
  for (Eigen::Index j = 0; j < count; ++j) {
    const double d = (pa.segment<3>(3 * j) - pb.segment<3>(3 * j)).norm();
    sum += d;
    if (worst && d > farthest) {
      farthest = d;
      char text[96];
      std::snprintf(text, sizeof text, "%s %.0f", skinner.model().landmarks[j].name.c_str(),
                    100 * d);
      *worst = text;
    }
  }
  return count ? 100 * sum / static_cast<double>(count) : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Scores and re-tracks the true and the fitted pose of chosen frames");
  std::string sequence, result_path, spec = "default", basis, config, prior_path;
  std::vector<int> frames;
  app.add_option("sequence", sequence)->required();
  app.add_option("result", result_path)->required();
  app.add_option("--frames", frames)->delimiter(',')->required();
  app.add_option("--model", spec);
  app.add_option("--basis", basis);
  app.add_option("--config", config);
  app.add_option("--prior", prior_path, "A bodies train-prior file (default: the neutral prior)");
  CLI11_PARSE(app, argc, argv);
  try {
    using namespace bodies;
    const BodyModel model = LoadModel(spec, basis);
    const Eigen::VectorXd shape = ShapeFromGroundTruth(model, sequence);
    FitSettings settings;
    if (!config.empty()) LoadFitConfig(config, &settings);
    std::ifstream gt_file(sequence + "/gt/gt.json"), result_file(result_path);
    if (!gt_file) ThrowInputError(sequence + "/gt/gt.json", "cannot open");
    if (!result_file) ThrowInputError(result_path, "cannot open");
    const nlohmann::json gt = nlohmann::json::parse(gt_file);
    const nlohmann::json result = nlohmann::json::parse(result_file);
    SequenceReader reader(sequence);
    std::optional<PosePrior> prior;
    if (!prior_path.empty()) prior = PosePrior::Load(prior_path);
    const PosePrior* prior_ptr = prior ? &*prior : nullptr;
    TrackerOptions score_options = settings.tracker;
    score_options.outer_iterations = 0;
    Tracker scorer(model, shape, score_options, prior_ptr);
    Tracker tracker(model, shape, settings.tracker, prior_ptr);
    Skinner skinner(model);
    skinner.SetShape(shape);
    Image<std::uint16_t> depth;
    std::printf("%6s %-8s %8s %8s %8s %8s | %-22s\n", "frame", "pose", "err cm", "discr mm",
                "explain", "cover", "tracked from it: err, discr, explain");
    for (const int f : frames) {
      if (f < 0 || f >= reader.num_frames()) ThrowInputError(sequence, "frame out of range");
      reader.ReadDepth(f, depth);
      const Eigen::VectorXd truth = PoseOf(gt["frames"][f]);
      const Eigen::VectorXd fitted = PoseOf(result["frames"][f]);
      const Eigen::VectorXd previous = f > 0 ? PoseOf(result["frames"][f - 1]) : fitted;
      // The fitted pose with one arm (upper arm and forearm) as it truly is.
      Eigen::VectorXd true_arm[2] = {fitted, fitted};
      for (int side = 0; side < 2; ++side) {
        for (const char* joint : {"shoulder", "elbow"}) {
          const int l = model.FindLandmark(std::string(side == 0 ? "left_" : "right_") + joint);
          const int column = l >= 0 ? PoseColumn(model, model.landmarks[l].bone) : -1;
          if (column >= 0) true_arm[side].segment<3>(column) = truth.segment<3>(column);
        }
      }
      const struct {
        const char* name;
        const Eigen::VectorXd* pose;
      } rows[] = {{"true", &truth},
                  {"fitted", &fitted},
                  {"prev fit", &previous},
                  {"fit+L arm", &true_arm[0]},
                  {"fit+R arm", &true_arm[1]}};
      for (const auto& row : rows) {
        scorer.TrackFrame(depth, reader.info().depth_scale, reader.info().camera, nullptr,
                          *row.pose, false, sequence);
        const TrackerSummary s = scorer.summary();
        const Eigen::VectorXd tracked =
            tracker.TrackFrame(depth, reader.info().depth_scale, reader.info().camera, nullptr,
                               *row.pose, false, sequence);
        const TrackerSummary t = tracker.summary();
        std::string worst_before, worst_after;
        const double before = LandmarkError(skinner, *row.pose, truth, &worst_before);
        const double after = LandmarkError(skinner, tracked, truth, &worst_after);
        std::printf("%6d %-9s %8.2f %8.2f %8.3f %8.3f %6d | %6.2f %8.2f %8.3f   worst %s -> %s\n",
                    f, row.name, before, 1000 * s.discrepancy_m, s.explained, s.coverage,
                    s.mask_pixels, after, 1000 * t.discrepancy_m, t.explained, worst_before.c_str(),
                    worst_after.c_str());
      }
    }
  } catch (const bodies::InputError& e) {
    std::fprintf(stderr, "track_probe: %s\n", e.what());
    return 2;
  }
  return 0;
}
