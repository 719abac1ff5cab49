#include "pipeline/fit_settings.h"

#include <fstream>
#include <functional>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_file.h"

namespace bodies {
namespace {

using ValuePointer = std::variant<double*, float*, int*, bool*>;

struct Binding {
  const char* section;
  const char* key;
  ValuePointer value;
};

// One table for reading and writing, so the two can never disagree.
std::vector<Binding> Bindings(FitSettings& s) {
  TrackerOptions& t = s.tracker;
  PoseProblemOptions& p = t.problem;
  ModelerOptions& m = s.modeler;
  FitOptions& f = s.fit;
  return {
      {"tracker", "outer_iterations", &t.outer_iterations},
      {"tracker", "ik_iterations", &t.ik_iterations},
      {"tracker", "inner_iterations", &t.inner_iterations},
      {"tracker", "use_surface", &t.use_surface},
      {"tracker", "use_contour", &t.use_contour},
      {"tracker", "max_surface_distance_m", &t.max_surface_distance_m},
      {"tracker", "max_normal_angle_rad", &t.max_normal_angle_rad},
      {"tracker", "visibility_tolerance_m", &t.visibility_tolerance_m},
      {"tracker", "surface_vertex_stride", &t.surface_vertex_stride},
      {"tracker", "max_contour_distance_px", &t.max_contour_distance_px},
      {"tracker", "max_contour_normal_angle_rad", &t.max_contour_normal_angle_rad},
      {"tracker", "max_feature_jump_m", &t.max_feature_jump_m},
      {"tracker", "min_overlap", &t.min_overlap},
      {"tracker", "prediction_gain", &t.prediction_gain},
      {"tracker", "mirror_hidden_arm", &t.mirror_hidden_arm},
      {"tracker", "hidden_arm_max_matches", &t.hidden_arm_max_matches},
      {"tracker", "hidden_arm_smoothness_scale", &t.hidden_arm_smoothness_scale},
      {"tracker", "hidden_arm_feature_weight", &t.hidden_arm_feature_weight},
      {"tracker", "max_discrepancy_m", &t.max_discrepancy_m},
      {"tracker", "discrepancy_truncation_m", &t.discrepancy_truncation_m},
      {"tracker", "failure_discrepancy_ratio", &t.failure_discrepancy_ratio},
      {"tracker", "failure_uncovered_ratio", &t.failure_uncovered_ratio},
      {"tracker", "min_uncovered_fraction", &t.min_uncovered_fraction},
      {"tracker", "discrepancy_window", &t.discrepancy_window},
      {"tracker", "recovery_yaw_penalty_m", &t.recovery_yaw_penalty_m},
      {"tracker", "recovery_motion_penalty", &t.recovery_motion_penalty},
      {"tracker", "max_unrecovered_frames", &t.max_unrecovered_frames},
      {"tracker", "arm_check_interval", &t.arm_check_interval},
      {"tracker", "first_frame_rest_retrack", &t.first_frame_rest_retrack},
      {"tracker", "start_on_floor", &t.start_on_floor},
      {"tracker", "outline_closing_px", &t.outline_closing_px},
      {"tracker", "outline_edge_bleed_px", &t.outline_edge_bleed_px},
      {"tracker", "outline_arm_extra_bleed_px", &t.outline_arm_extra_bleed_px},
      {"tracker", "outline_edge_grazing_rad", &t.outline_edge_grazing_rad},
      {"tracker", "recovery_arm_motion_penalty", &t.recovery_arm_motion_penalty},
      {"tracker", "recovery_arm_min_explained_gain", &t.recovery_arm_min_explained_gain},
      {"tracker", "recovery_arm_screen_tolerance_m", &t.recovery_arm_screen_tolerance_m},
      {"tracker", "contour_robust_scale_px", &t.contour_robust_scale_px},
      {"tracker", "surface_robust_scale_m", &t.surface_robust_scale_m},
      {"tracker", "free_space_min_px", &t.free_space_min_px},
      {"tracker", "free_space_weight", &t.free_space_weight},
      {"tracker", "border_margin_px", &t.border_margin_px},
      {"tracker", "floor_contour_margin_m", &t.floor_contour_margin_m},
      {"segmentation", "neighbour_jump_m", &t.segmentation.neighbour_jump_m},
      {"segmentation", "bridge_gap_px", &t.segmentation.bridge_gap_px},
      {"segmentation", "bridge_depth_m", &t.segmentation.bridge_depth_m},
      {"segmentation", "seed_box_margin_m", &t.segmentation.seed_box_margin_m},
      {"segmentation", "seed_depth_tolerance_m", &t.segmentation.seed_depth_tolerance_m},
      {"weights", "surface", &p.surface.weight},
      {"weights", "contour", &p.contour.weight},
      {"weights", "smoothness", &p.smoothness.weight},
      {"weights", "neutral_prior", &p.prior.neutral_weight},
      {"weights", "prior_projection", &p.prior.projection_weight},
      {"weights", "prior_deviation", &p.prior.deviation_weight},
      {"weights", "feature_initial", &t.feature_schedule.initial_weight},
      {"weights", "feature_decay", &t.feature_schedule.decay},
      {"weights", "feature_zero_from", &t.feature_schedule.zero_from},
      {"solver", "initial_damping", &p.solver.initial_damping},
      {"solver", "min_gain_ratio", &p.solver.min_gain_ratio},
      {"modeler", "surface_weight", &m.surface_weight},
      {"modeler", "contour_weight", &m.contour_weight},
      {"modeler", "contour_offset_px", &m.contour_offset_px},
      {"modeler", "temporal_decay", &m.accumulation.temporal_decay},
      {"modeler", "pose_damping", &m.pose_damping},
      {"modeler", "part_balance", &m.part_balance},
      {"modeler", "max_part_boost", &m.max_part_boost},
      {"modeler", "regularization_weight", &m.solver.regularization_weight},
      {"modeler", "relaxation", &m.solver.relaxation},
      {"modeler", "tolerance", &m.solver.tolerance},
      {"modeler", "max_sweeps", &m.solver.max_sweeps},
      {"fit", "offline_passes", &f.offline_passes},
      {"fit", "outline_rematch", &f.outline_rematch},
      {"fit", "outline_contour_only", &f.outline_contour_only},
      {"fit", "final_shape_from_all_frames", &f.final_shape_from_all_frames},
      {"fit", "shape_tolerance", &f.shape_tolerance},
      {"fit", "min_frame_overlap", &f.min_frame_overlap},
      {"fit", "min_frame_explained", &f.min_frame_explained},
      {"fit", "max_frame_discrepancy_m", &f.max_frame_discrepancy_m},
      {"fit", "warmup_frames", &f.warmup_frames},
      {"fit", "skeleton_scaling", &f.skeleton_scaling},
      {"fit", "texture_stride", &f.texture_stride},
      {"texture", "texture_size", &s.texture.texture_size},
      {"texture", "min_cosine", &s.texture.min_cosine},
      {"texture", "depth_tolerance_m", &s.texture.depth_tolerance_m},
  };
}

}  // namespace

void FitOptions::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) ThrowInputError("FitOptions", what);
  };
  require(offline_passes >= 1, "offline_passes must be >= 1");
  require(shape_tolerance > 0, "shape_tolerance must be > 0");
  require(min_frame_overlap >= 0 && min_frame_overlap <= 1, "min_frame_overlap must be in [0, 1]");
  require(min_frame_explained >= 0 && min_frame_explained <= 1,
          "min_frame_explained must be in [0, 1]");
  require(max_frame_discrepancy_m > 0, "max_frame_discrepancy_m must be > 0");
  require(warmup_frames >= 0, "warmup_frames must be >= 0");
  require(texture_stride >= 1, "texture_stride must be >= 1");
}

void FitSettings::Check() const {
  tracker.Check();
  modeler.Check();
  fit.Check();
  texture.Check();
}

void ApplyFitConfig(const nlohmann::json& config, const std::string& source,
                    FitSettings* settings) {
  if (!config.is_object()) ThrowInputError(source, "config must be a JSON object of sections");
  const std::vector<Binding> bindings = Bindings(*settings);
  for (const auto& [section, values] : config.items()) {
    if (!values.is_object())
      ThrowInputError(source, "section \"" + section + "\" must be an object");
    for (const auto& item : values.items()) {
      // Named references, not a structured binding: clang 14 (the sanitizer build) cannot
      // capture bindings in the lambda below.
      const std::string& key = item.key();
      const nlohmann::json& value = item.value();
      const std::string where = "\"" + section + "." + key + "\"";
      const Binding* found = nullptr;
      for (const Binding& b : bindings)
        if (section == b.section && key == b.key) found = &b;
      if (!found) ThrowInputError(source, "unknown setting " + where);
      std::visit(
          [&](auto* target) {
            using T = std::remove_pointer_t<decltype(target)>;
            if constexpr (std::is_same_v<T, bool>) {
              if (!value.is_boolean()) ThrowInputError(source, where + " must be true or false");
              *target = value.get<bool>();
            } else if constexpr (std::is_same_v<T, int>) {
              if (!value.is_number_integer())
                ThrowInputError(source, where + " must be an integer");
              *target = value.get<int>();
            } else {
              if (!value.is_number() || !std::isfinite(value.get<double>()))
                ThrowInputError(source, where + " must be a finite number");
              *target = static_cast<T>(value.get<double>());
            }
          },
          found->value);
    }
  }
  try {
    settings->Check();
  } catch (const InputError& e) {
    ThrowInputError(source, e.what());
  }
}

void LoadFitConfig(const std::string& path, FitSettings* settings) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, "cannot open config file");
  nlohmann::json config;
  try {
    config = nlohmann::json::parse(in, JsonDepthLimit(path));
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError(path, std::string("bad JSON: ") + e.what());
  }
  ApplyFitConfig(config, path, settings);
}

nlohmann::json FitConfigJson(const FitSettings& settings) {
  FitSettings copy = settings;
  nlohmann::json out = nlohmann::json::object();
  for (const Binding& b : Bindings(copy))
    std::visit([&](auto* value) { out[b.section][b.key] = *value; }, b.value);
  return out;
}

}  // namespace bodies
