#include "pipeline/fit_settings.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace bodies {
namespace {

std::string ErrorOf(const nlohmann::json& config) {
  FitSettings settings;
  try {
    ApplyFitConfig(config, "config.json", &settings);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(FitSettings, ConfigSetsEachKindOfValueAndLeavesTheRest) {
  FitSettings settings;
  ApplyFitConfig({{"weights", {{"surface", 2.5}}},
                  {"tracker", {{"outer_iterations", 5}, {"use_contour", false}}},
                  {"segmentation", {{"seed_box_margin_m", 0.5}}}},
                 "config.json", &settings);
  EXPECT_EQ(settings.tracker.problem.surface.weight, 2.5);
  EXPECT_EQ(settings.tracker.outer_iterations, 5);
  EXPECT_FALSE(settings.tracker.use_contour);
  EXPECT_FLOAT_EQ(settings.tracker.segmentation.seed_box_margin_m, 0.5f);
  EXPECT_EQ(settings.tracker.problem.contour.weight, FitSettings{}.tracker.problem.contour.weight);
}

TEST(FitSettings, PrintedDefaultsReadBackToTheSameSettings) {
  const nlohmann::json defaults = FitConfigJson(FitSettings{});
  EXPECT_GT(defaults.size(), 4u);
  FitSettings settings;
  settings.tracker.outer_iterations = 9;
  ApplyFitConfig(defaults, "defaults.json", &settings);
  EXPECT_EQ(FitConfigJson(settings), defaults);
}

TEST(FitSettings, RejectsUnknownKeysWrongTypesAndBadValuesNamingTheFileAndKey) {
  EXPECT_NE(ErrorOf({{"weights", {{"surfce", 1.0}}}}).find("config.json"), std::string::npos);
  EXPECT_NE(ErrorOf({{"weights", {{"surfce", 1.0}}}}).find("weights.surfce"), std::string::npos);
  EXPECT_NE(ErrorOf({{"nonsense", {{"a", 1}}}}).find("nonsense.a"), std::string::npos);
  EXPECT_NE(ErrorOf({{"tracker", {{"outer_iterations", 2.5}}}}).find("integer"), std::string::npos);
  EXPECT_NE(ErrorOf({{"tracker", {{"use_contour", 1}}}}).find("true or false"), std::string::npos);
  EXPECT_NE(ErrorOf({{"weights", "surface"}}).find("must be an object"), std::string::npos);
  EXPECT_NE(ErrorOf({{"fit", {{"min_frame_overlap", 2.0}}}}).find("min_frame_overlap"),
            std::string::npos);
  EXPECT_EQ(ErrorOf({{"weights", {{"surface", 1.0}}}}), "");
}

}  // namespace
}  // namespace bodies
