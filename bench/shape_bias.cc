// Where the shape fit's measurement bias comes from: tracks a simulated sequence with the TRUE
// shape held fixed (so the poses are as good as tracking gets), feeds every frame's surface and
// contour correspondences into three Modelers (surface only, contour only, both; gamma = 1), and
// solves each from the true shape and from the mean shape. A term whose minimiser moves the
// girths away from the truth at near-true poses is biased.
//
// Usage: shape_bias SEQ --model SPEC [--basis NAME] [--reg W] [--contour-weight W] [--frames N]
//                   [--config FILE]   (a `bodies fit --config` file, applied before the flags)
//                   [--track-with RESULT]  (track with that fit's shape instead of the truth)
//                   [--no-landmarks]  (track from depth alone, as `fit --no-landmarks`)
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/sequence.h"
#include "measure/measurements.h"
#include "model/model_spec.h"
#include "pipeline/fit_session.h"
#include "pipeline/modeler.h"
#include "pipeline/session.h"

int main(int argc, char** argv) {
  CLI::App app("Measurement bias of each modelling term at near-true poses");
  std::string sequence, spec = "default", basis, config, track_with;
  double reg = -1, contour_weight = -1;
  int frames = 0;
  bool no_landmarks = false;
  app.add_option("sequence", sequence)->required();
  app.add_option("--model", spec);
  app.add_option("--basis", basis);
  app.add_option("--reg", reg);
  app.add_option("--contour-weight", contour_weight);
  app.add_option("--frames", frames);
  app.add_option("--config", config);
  app.add_option("--track-with", track_with);
  app.add_flag("--no-landmarks", no_landmarks);
  CLI11_PARSE(app, argc, argv);
  try {
    using namespace bodies;
    const BodyModel model = LoadModel(spec, basis);
    const Eigen::VectorXd truth = ShapeFromGroundTruth(model, sequence);
    SequenceReader reader(sequence);
    FitSessionOptions options;
    options.fixed_shape = truth;
    if (!track_with.empty()) {
      std::ifstream file(track_with);
      const nlohmann::json result = nlohmann::json::parse(file);
      for (int k = 0; k < model.num_shapes(); ++k)
        (*options.fixed_shape)[k] = result["shape"][model.blendshape_names[k]].get<double>();
    }
    options.max_frames = frames;
    options.use_landmarks = !no_landmarks;
    if (!config.empty()) LoadFitConfig(config, &options.settings);
    ModelerOptions modeler_options = options.settings.modeler;
    modeler_options.accumulation.temporal_decay = 1.0;
    if (reg >= 0) modeler_options.solver.regularization_weight = reg;
    if (contour_weight >= 0) modeler_options.contour_weight = contour_weight;
    const char* names[] = {"surface", "contour", "both"};
    std::vector<Modeler> modelers;
    for (int m = 0; m < 3; ++m) modelers.emplace_back(model, modeler_options);
    for (Modeler& m : modelers) m.SetShape(truth);
    // Per frame the surface-only modeler took: J^T r at the truth, the depth discrepancy, and
    // the 30-frame bin of its index.
    std::vector<Eigen::VectorXd> gradients;
    std::vector<double> discrepancies;
    std::vector<std::size_t> bin_of;
    std::vector<ContourCorrespondence> outline;
    Eigen::VectorXd posed;
    // Mean signed residual of the rows the modelers take, per group of body parts (trunk, arms,
    // legs) over every frame: surface n^T (v - x) in mm, outline m^T (pi(v) - u) in px (+ = the
    // model outside its target). A part whose mean is off zero at the true shape is biased.
    const std::vector<BodyPart> vertex_part = BodyPartOfVertices(model);
    auto group_of = [&](int vertex) {
      const BodyPart part = vertex_part[vertex];
      return part == BodyPart::kTrunk                                    ? 0
             : part == BodyPart::kLeftArm || part == BodyPart::kRightArm ? 1
                                                                         : 2;
    };
    double part_sum[2][3] = {}, part_weight[2][3] = {};
    options.on_frame = [&](int, const FitFrame& frame, Tracker& tracker) {
      const std::span<const SurfaceCorrespondence> surface = tracker.surface_matches();
      // The outline matches only, as FitSequence feeds its Modeler (FitOptions).
      if (options.settings.fit.outline_rematch)
        tracker.OutlineMatches(&outline);
      else
        OutlineContourMatches(tracker.person_mask(), tracker.contour_matches(), &outline);
      const std::span<const ContourCorrespondence> contour = outline;
      const bool added = modelers[0].AddFrame(tracker.skinner(), surface, {}, tracker.camera());
      modelers[1].AddFrame(tracker.skinner(), {}, contour, tracker.camera());
      modelers[2].AddFrame(tracker.skinner(), surface, contour, tracker.camera());
      tracker.skinner().PoseVertices(posed);  // at the true shape and the tracked pose
      if (added) {
        for (const SurfaceCorrespondence& c : surface) {
          const int g = group_of(c.vertex);
          part_sum[0][g] +=
              c.weight * 1000 *
              c.normal_in_camera.dot(posed.segment<3>(3 * c.vertex) - c.point_in_camera);
          part_weight[0][g] += c.weight;
        }
        for (const ContourCorrespondence& c : outline) {
          const int g = group_of(c.vertex);
          part_sum[1][g] +=
              c.weight *
              c.normal.dot(tracker.camera().Project(posed.segment<3>(3 * c.vertex)) - c.pixel);
          part_weight[1][g] += c.weight;
        }
      }
      if (frame.index % 15 == 0) {
        // Signed point-to-plane residuals n^T (v - x) at the true shape, by the angle between
        // the scan normal and the viewing ray: a bias shows as a mean away from zero.
        double sum[4] = {0, 0, 0, 0}, weight[4] = {0, 0, 0, 0};
        for (const SurfaceCorrespondence& c : surface) {
          const Eigen::Vector3d v = posed.segment<3>(3 * c.vertex);
          const double r = c.normal_in_camera.dot(v - c.point_in_camera);
          const double cosine = std::abs(c.normal_in_camera.dot(c.point_in_camera.normalized()));
          const int bin = cosine > 0.9 ? 0 : cosine > 0.7 ? 1 : cosine > 0.4 ? 2 : 3;
          sum[bin] += c.weight * r;
          weight[bin] += c.weight;
        }
        // Contour: the signed offset (px, + = the model outside the data) of each outline
        // match's vertex and of the render boundary pixels it stands for.
        double vertex_sum = 0, boundary_sum = 0, matched_weight = 0;
        for (const ContourCorrespondence& c : outline) {
          const Eigen::Vector3d v = posed.segment<3>(3 * c.vertex);
          for (const SilhouetteVertex& s : tracker.silhouette()) {
            if (s.vertex != c.vertex) continue;
            vertex_sum += c.weight * c.normal.dot(tracker.camera().Project(v) - c.pixel);
            boundary_sum += c.weight * c.normal.dot(s.pixel.cast<double>() - c.pixel);
            matched_weight += c.weight;
            break;
          }
        }
        std::fprintf(stderr, "contour offset px: vertex %+.2f boundary %+.2f  ",
                     vertex_sum / std::max(matched_weight, 1e-9),
                     boundary_sum / std::max(matched_weight, 1e-9));
        std::fprintf(stderr,
                     "frame %3d surface %4zu contour %4zu  mean residual mm by cos:", frame.index,
                     surface.size(), contour.size());
        for (int b = 0; b < 4; ++b)
          std::fprintf(stderr, " %+.2f (%.0f)", weight[b] > 0 ? 1000 * sum[b] / weight[b] : 0.0,
                       weight[b]);
        std::fprintf(stderr, "\n");
      }
      if (!added) return;  // last_frame() would still be the previous frame's
      gradients.push_back(modelers[0].last_frame().Jtr);
      discrepancies.push_back(tracker.summary().discrepancy_m);
      bin_of.push_back(static_cast<std::size_t>(frame.index) / 30);
    };
    FitSequence(model, reader, options);
    std::printf("mean residual by part (trunk / arms / legs): surface mm");
    for (int g = 0; g < 3; ++g)
      std::printf(" %+.3f", part_sum[0][g] / std::max(part_weight[0][g], 1e-9));
    std::printf(", outline px");
    for (int g = 0; g < 3; ++g)
      std::printf(" %+.3f", part_sum[1][g] / std::max(part_weight[1][g], 1e-9));
    std::printf("\n");
    const nlohmann::json true_cm = MeasurementsToJson(MeasureBody(model, truth));
    std::printf("%-16s", "term/start");
    for (const auto& [key, value] : true_cm.items()) std::printf(" %9s", key.c_str());
    std::printf("\n%-16s", "truth");
    for (const auto& [key, value] : true_cm.items()) std::printf(" %9.2f", value.get<double>());
    std::printf("\n");
    for (int m = 0; m < 3; ++m) {
      for (int start = 0; start < 2; ++start) {
        modelers[m].SetShape(start == 0 ? truth : Eigen::VectorXd::Zero(model.num_shapes()));
        const Eigen::VectorXd shape = modelers[m].Solve();
        const nlohmann::json cm = MeasurementsToJson(MeasureBody(model, shape));
        std::printf("%-8s %-7s", names[m], start == 0 ? "truth" : "mean");
        for (const auto& [key, value] : cm.items())
          std::printf(" %+9.2f", value.get<double>() - true_cm[key].get<double>());
        std::printf("\n");
        if (m == 0 && start == 0) {
          // Which frames push the surface-only solution away from the truth: each frame's
          // gradient along the solution's direction, summed over 30-frame bins.
          const Eigen::VectorXd direction = shape - truth;
          const std::size_t num_bins = bin_of.empty() ? 0 : bin_of.back() + 1;
          std::vector<double> push(num_bins, 0.0), discrepancy(num_bins, 0.0);
          std::vector<int> count(num_bins, 0);
          for (std::size_t f = 0; f < gradients.size(); ++f) {
            push[bin_of[f]] += -gradients[f].dot(direction);
            discrepancy[bin_of[f]] += discrepancies[f];
            ++count[bin_of[f]];
          }
          std::printf("  push per 30 frames:");
          for (double b : push) std::printf(" %.3g", b);
          std::printf("\n  discrepancy per 30 frames (mm):");
          for (std::size_t b = 0; b < num_bins; ++b)
            std::printf(" %.1f", count[b] > 0 ? 1000 * discrepancy[b] / count[b] : 0.0);
          std::printf("\n");
        }
      }
    }
  } catch (const bodies::InputError& e) {
    std::fprintf(stderr, "shape_bias: %s\n", e.what());
    return 2;
  }
  return 0;
}
