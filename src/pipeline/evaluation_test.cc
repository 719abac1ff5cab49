#include "pipeline/evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/error.h"
#include "model/body_model.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

// --- statistics ------------------------------------------------------------------------------

TEST(EvaluationStatistics, StudentTQuantileMatchesTables) {
  // t_{0.975} from statistical tables (to the digits quoted there).
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.7062047, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.975, 4), 2.7764451, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.975, 9), 2.2621572, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.975, 30), 2.0422725, 1e-6);
  // One degree of freedom is the Cauchy distribution: t = tan(pi (p - 1/2)).
  EXPECT_NEAR(StudentTQuantile(0.9, 1), std::tan(M_PI * 0.4), 1e-9);
  // Two: t = (2p - 1) sqrt(2 / (4 p (1 - p))).
  EXPECT_NEAR(StudentTQuantile(0.975, 2), 0.95 * std::sqrt(2.0 / (4 * 0.975 * 0.025)), 1e-9);
  // Large degrees of freedom tend to the normal quantile 1.959964.
  EXPECT_NEAR(StudentTQuantile(0.975, 1000000), 1.959964, 1e-5);
}

TEST(EvaluationStatistics, StudentTQuantileIsOddAroundOneHalf) {
  EXPECT_NEAR(StudentTQuantile(0.025, 4), -2.7764451, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.5, 7), 0.0, 1e-12);
}

TEST(EvaluationStatistics, MeanAndSampleStandardDeviation) {
  const std::vector<double> values = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(Mean(values), 5.0);
  EXPECT_NEAR(SampleStandardDeviation(values), std::sqrt(32.0 / 7.0), 1e-12);
}

TEST(EvaluationStatistics, PercentileInterpolatesBetweenOrderStatistics) {
  const std::vector<double> values = {5, 1, 4, 2, 3};
  EXPECT_DOUBLE_EQ(Percentile(values, 0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(values, 50), 3.0);
  EXPECT_NEAR(Percentile(values, 95), 4.8, 1e-12);  // rank 4 * 0.95 = 3.8
  EXPECT_DOUBLE_EQ(Percentile(values, 100), 5.0);
  EXPECT_DOUBLE_EQ(Percentile({7.0}, 95), 7.0);
}

TEST(EvaluationStatistics, ConfidenceIntervalUsesStudentT) {
  const std::vector<double> values = {1, 2, 3, 4, 5};
  const auto interval = MeanConfidenceInterval(values, 0.95);
  ASSERT_TRUE(interval.has_value());
  // mean 3, s = sqrt(2.5), half width t_{0.975, 4} s / sqrt(5) = 1.963243.
  EXPECT_NEAR(interval->low, 3.0 - 1.9632432, 1e-6);
  EXPECT_NEAR(interval->high, 3.0 + 1.9632432, 1e-6);
  EXPECT_FALSE(MeanConfidenceInterval(std::vector<double>{1.0}, 0.95).has_value());
}

// --- synthetic result / ground truth pairs ----------------------------------------------------

constexpr int kFrames = 3;

std::map<std::string, double> TrueMeasurements() {
  return {{"chest", 95.0}, {"waist", 80.0},     {"hips", 100.0},
          {"thigh", 55.0}, {"upper_arm", 30.0}, {"height", 175.0}};
}

nlohmann::json MakeGt(int subject_seed) {
  nlohmann::json frames = nlohmann::json::array();
  for (int f = 0; f < kFrames; ++f) {
    nlohmann::json joints = nlohmann::json::object();
    int j = 0;
    for (const std::string& name : TrackerJointNames()) {
      joints[name] = {0.1 * j, -0.05 * j + 0.01 * f, 2.0 + 0.02 * f};
      ++j;
    }
    frames.push_back({{"index", f}, {"joints_camera", joints}});
  }
  return {{"format", "bodies-gt/1"},
          {"model", "default"},
          {"subject", {{"kind", "random"}, {"seed", subject_seed}}},
          {"measurements_cm", TrueMeasurements()},
          {"frames", frames}};
}

// Every joint 5 cm off (3, 4, 0 cm), except the head of the last frame, 12 cm off along z.
// Measurements: the truth plus `errors_cm` (none: a --track-only result).
nlohmann::json MakeResult(const nlohmann::json& gt,
                          const std::map<std::string, double>& errors_cm) {
  nlohmann::json result = {{"format", "bodies-result/1"}, {"model", gt["model"]}};
  result["frames"] = gt["frames"];
  for (int f = 0; f < kFrames; ++f) {
    for (auto& [name, p] : result["frames"][f]["joints_camera"].items()) {
      if (name == "head" && f == kFrames - 1) {
        p[2] = p[2].get<double>() + 0.12;
      } else {
        p[0] = p[0].get<double>() + 0.03;
        p[1] = p[1].get<double>() + 0.04;
      }
    }
  }
  if (!errors_cm.empty()) {
    nlohmann::json m = nlohmann::json::object();
    for (const auto& [name, value] : TrueMeasurements()) m[name] = value + errors_cm.at(name);
    result["measurements_cm"] = m;
  }
  return result;
}

const MeasurementAccuracy& AccuracyOf(const Evaluation& e, const std::string& name) {
  for (const MeasurementAccuracy& a : e.accuracy) {
    if (a.name == name) return a;
  }
  ADD_FAILURE() << "no accuracy for " << name;
  return e.accuracy.front();
}

TEST(Evaluation, JointErrorsOfKnownOffsets) {
  const nlohmann::json gt = MakeGt(1);
  const SequenceEvaluation s = EvaluateSequence(MakeResult(gt, {}), "r.json", gt, "gt.json");
  EXPECT_EQ(s.frames, kFrames);
  EXPECT_TRUE(s.measurements.empty());
  EXPECT_EQ(s.joints.samples, 45);
  EXPECT_NEAR(s.joints.mean_cm, (44 * 5.0 + 12.0) / 45.0, 1e-9);
  EXPECT_NEAR(s.joints.p95_cm, 5.0, 1e-9);  // rank 44 * 0.95 = 41.8, among the 5 cm errors
  EXPECT_NEAR(s.joints.max_cm, 12.0, 1e-9);
  ASSERT_EQ(s.joints.per_joint.size(), 15u);
  EXPECT_EQ(s.joints.per_joint[0].name, "head");  // tracker order, not alphabetical
  EXPECT_NEAR(s.joints.per_joint[0].mean_cm, (5.0 + 5.0 + 12.0) / 3.0, 1e-9);
  EXPECT_EQ(s.joints.per_joint[1].name, "neck");
  EXPECT_NEAR(s.joints.per_joint[1].mean_cm, 5.0, 1e-9);
}

TEST(Evaluation, TrackOnlyResultsGiveJointErrorsAndSayWhy) {
  const nlohmann::json gt = MakeGt(1);
  std::vector<SequenceEvaluation> sequences;
  sequences.push_back(EvaluateSequence(MakeResult(gt, {}), "r.json", gt, "gt.json"));
  const Evaluation e = Evaluate(sequences, EvaluationOptions{});
  EXPECT_EQ(e.sequences_with_measurements, 0);
  EXPECT_TRUE(e.accuracy.empty());
  EXPECT_TRUE(e.repeatability.empty());
  ASSERT_EQ(e.notes.size(), 1u);
  EXPECT_NE(e.notes[0].find("joint errors only"), std::string::npos);
  const nlohmann::json j = EvaluationToJson(e);
  EXPECT_TRUE(j["sequences"][0]["measurements_cm"].is_null());
  EXPECT_NEAR(j["joints_cm"]["max"].get<double>(), 12.0, 1e-9);
}

// Five sequences of one subject with chosen measurement errors (cm): the verdicts follow the
// whole 95 % interval, not the mean alone.
Evaluation FiveSequences() {
  const std::vector<std::map<std::string, double>> errors = {
      {{"chest", 0.1},
       {"waist", 0.2},
       {"hips", -0.5},
       {"thigh", -1.0},
       {"upper_arm", 0.1},
       {"height", 1.0}},
      {{"chest", 0.2},
       {"waist", 0.4},
       {"hips", -0.5},
       {"thigh", -1.0},
       {"upper_arm", -0.1},
       {"height", 1.0}},
      {{"chest", 0.3},
       {"waist", 0.6},
       {"hips", -0.5},
       {"thigh", -1.0},
       {"upper_arm", 0.0},
       {"height", 1.0}},
      {{"chest", 0.2},
       {"waist", 0.8},
       {"hips", -0.5},
       {"thigh", -1.0},
       {"upper_arm", 0.1},
       {"height", 1.0}},
      {{"chest", 0.2},
       {"waist", 1.0},
       {"hips", -0.5},
       {"thigh", -1.0},
       {"upper_arm", -0.1},
       {"height", 1.0}},
  };
  const nlohmann::json gt = MakeGt(7);
  std::vector<SequenceEvaluation> sequences;
  for (const auto& e : errors) {
    sequences.push_back(EvaluateSequence(MakeResult(gt, e), "r.json", gt, "gt.json"));
  }
  return Evaluate(sequences, EvaluationOptions{});
}

// A measurement a fit reports unavailable (null: its site never in view) enters no accuracy
// figure: the stature unavailable in two of three results is scored on the third alone, and one
// unavailable in every result is not scored at all.
TEST(Evaluation, UnavailableMeasurementsAreLeftOut) {
  const nlohmann::json gt = MakeGt(7);
  const std::map<std::string, double> errors = {{"chest", 0.1},     {"waist", 0.2},
                                                {"hips", 0.3},      {"thigh", 0.4},
                                                {"upper_arm", 0.1}, {"height", 1.0}};
  std::vector<SequenceEvaluation> sequences;
  for (int k = 0; k < 3; ++k) {
    nlohmann::json result = MakeResult(gt, errors);
    if (k < 2) result["measurements_cm"]["height"] = nullptr;
    result["measurements_cm"]["thigh"] = nullptr;
    sequences.push_back(EvaluateSequence(result, "r.json", gt, "gt.json"));
  }
  const Evaluation e = Evaluate(sequences, EvaluationOptions{});
  EXPECT_EQ(AccuracyOf(e, "height").sequences, 1);
  EXPECT_NEAR(AccuracyOf(e, "height").mean_error_cm, 1.0, 1e-9);
  EXPECT_EQ(AccuracyOf(e, "chest").sequences, 3);
  for (const MeasurementAccuracy& a : e.accuracy) EXPECT_NE(a.name, "thigh");
  EXPECT_TRUE(EvaluationToJson(e)["sequences"][0]["measurements_cm"]["thigh"].is_null());
}

// A loose layer's sequence has the outer surface's girths too: --truth outer scores against them.
TEST(Evaluation, OuterTruthScoresAgainstTheLayersMeasurements) {
  nlohmann::json gt = MakeGt(7);
  const std::map<std::string, double> errors = {{"chest", 3.0},     {"waist", 3.0},
                                                {"hips", 3.0},      {"thigh", 2.0},
                                                {"upper_arm", 1.0}, {"height", 0.0}};
  const nlohmann::json result = MakeResult(gt, errors);
  EXPECT_THROW(EvaluateSequence(result, "r.json", gt, "gt.json", "measurements_outer_cm"),
               InputError);
  nlohmann::json outer = gt["measurements_cm"];
  for (const auto& [name, error] : errors) outer[name] = outer[name].get<double>() + 0.5 * error;
  gt["measurements_outer_cm"] = outer;
  const SequenceEvaluation body = EvaluateSequence(result, "r.json", gt, "gt.json");
  const SequenceEvaluation over =
      EvaluateSequence(result, "r.json", gt, "gt.json", "measurements_outer_cm");
  ASSERT_EQ(body.measurements.size(), over.measurements.size());
  for (std::size_t k = 0; k < body.measurements.size(); ++k) {
    const std::string& name = body.measurements[k].name;
    EXPECT_NEAR(body.measurements[k].error_cm, errors.at(name), 1e-9) << name;
    EXPECT_NEAR(over.measurements[k].error_cm, 0.5 * errors.at(name), 1e-9) << name;
  }
}

TEST(Evaluation, IsoVerdictNeedsTheWholeIntervalWithinTheLimit) {
  const Evaluation e = FiveSequences();
  EXPECT_EQ(e.sequences_with_measurements, 5);
  const MeasurementAccuracy& chest = AccuracyOf(e, "chest");
  EXPECT_EQ(chest.sequences, 5);
  EXPECT_NEAR(chest.mean_error_cm, 0.2, 1e-9);
  // s = sqrt(0.005), half width 2.7764451 * s / sqrt(5) = 0.0877996.
  ASSERT_TRUE(chest.mean_error_interval_cm.has_value());
  EXPECT_NEAR(chest.mean_error_interval_cm->low, 0.2 - 0.0877996, 1e-6);
  EXPECT_NEAR(chest.mean_error_interval_cm->high, 0.2 + 0.0877996, 1e-6);
  EXPECT_NEAR(*chest.iso_limit_cm, 0.9, 1e-12);
  EXPECT_EQ(chest.verdict, IsoVerdict::kPass);

  // Mean 0.6 cm is within 9 mm, but the interval [0.207, 0.993] straddles the limit.
  const MeasurementAccuracy& waist = AccuracyOf(e, "waist");
  EXPECT_NEAR(waist.mean_error_cm, 0.6, 1e-9);
  EXPECT_NEAR(waist.mean_error_interval_cm->high, 0.6 + 0.3926486, 1e-6);
  EXPECT_EQ(waist.verdict, IsoVerdict::kFail);

  const MeasurementAccuracy& hips = AccuracyOf(e, "hips");  // no spread: a point interval
  EXPECT_NEAR(hips.mean_absolute_error_cm, 0.5, 1e-9);
  EXPECT_EQ(hips.verdict, IsoVerdict::kPass);
  EXPECT_EQ(AccuracyOf(e, "thigh").verdict, IsoVerdict::kFail);  // 1 cm off, limit 9 mm

  const MeasurementAccuracy& arm = AccuracyOf(e, "upper_arm");
  EXPECT_NEAR(arm.mean_error_cm, 0.0, 1e-9);
  EXPECT_NEAR(arm.mean_absolute_error_cm, 0.08, 1e-9);
  EXPECT_NEAR(*arm.iso_limit_cm, 0.4, 1e-12);
  EXPECT_EQ(arm.verdict, IsoVerdict::kPass);  // interval +-0.124 within 4 mm

  const MeasurementAccuracy& height = AccuracyOf(e, "height");
  EXPECT_FALSE(height.iso_limit_cm.has_value());
  EXPECT_EQ(height.verdict, IsoVerdict::kNoLimit);
  EXPECT_NEAR(height.mean_error_cm, 1.0, 1e-9);
}

TEST(Evaluation, OneSequenceGivesNoIntervalAndSaysSo) {
  const nlohmann::json gt = MakeGt(1);
  std::map<std::string, double> errors;
  for (const auto& [name, value] : TrueMeasurements()) errors[name] = 0.1;
  std::vector<SequenceEvaluation> sequences;
  sequences.push_back(EvaluateSequence(MakeResult(gt, errors), "r.json", gt, "gt.json"));
  const Evaluation e = Evaluate(sequences, EvaluationOptions{});
  const MeasurementAccuracy& chest = AccuracyOf(e, "chest");
  EXPECT_FALSE(chest.mean_error_interval_cm.has_value());
  EXPECT_EQ(chest.verdict, IsoVerdict::kNoInterval);
  EXPECT_NEAR(chest.mean_error_cm, 0.1, 1e-9);
  bool said = false;
  for (const std::string& note : e.notes)
    said |= note.find("no confidence interval") != std::string::npos;
  EXPECT_TRUE(said);
  const nlohmann::json j = EvaluationToJson(e);
  EXPECT_TRUE(j["accuracy_cm"]["chest"]["mean_error_interval"].is_null());
  EXPECT_EQ(j["accuracy_cm"]["chest"]["verdict"], "no interval");
}

TEST(Evaluation, RepeatabilityGroupsSequencesBySubject) {
  const nlohmann::json a = MakeGt(11);
  const nlohmann::json b = MakeGt(12);
  auto errors = [](double chest) {
    return std::map<std::string, double>{{"chest", chest}, {"waist", 0.0},     {"hips", 0.0},
                                         {"thigh", 0.0},   {"upper_arm", 0.0}, {"height", 0.0}};
  };
  std::vector<SequenceEvaluation> sequences;
  sequences.push_back(EvaluateSequence(MakeResult(a, errors(1.0)), "a1", a, "ga"));
  sequences.push_back(EvaluateSequence(MakeResult(b, errors(5.0)), "b1", b, "gb"));  // alone
  sequences.push_back(EvaluateSequence(MakeResult(a, errors(2.0)), "a2", a, "ga"));
  sequences.push_back(EvaluateSequence(MakeResult(a, {}), "a3", a, "ga"));  // no measurements
  sequences.push_back(EvaluateSequence(MakeResult(a, errors(3.0)), "a4", a, "ga"));
  const Evaluation e = Evaluate(sequences, EvaluationOptions{});
  ASSERT_EQ(e.repeatability.size(), 1u);
  const RepeatabilityGroup& g = e.repeatability[0];
  EXPECT_EQ(g.sequences, (std::vector<int>{0, 2, 4}));
  ASSERT_EQ(g.measurements[0].name, "chest");
  EXPECT_NEAR(g.measurements[0].mean_cm, 97.0, 1e-9);
  EXPECT_NEAR(g.measurements[0].standard_deviation_cm, 1.0, 1e-9);
  // Five girths, one with sigma 1: mean sigma 0.2 (height is left out).
  EXPECT_NEAR(g.mean_standard_deviation_cm, 0.2, 1e-9);
  ASSERT_TRUE(e.mean_standard_deviation_cm.has_value());
  EXPECT_NEAR(*e.mean_standard_deviation_cm, 0.2, 1e-9);
  EXPECT_EQ(e.sequences_with_measurements, 4);
  EXPECT_EQ(sequences[0].subject, sequences[2].subject);
  EXPECT_NE(sequences[0].subject, sequences[1].subject);
}

// --- bad input ---------------------------------------------------------------------------------

std::string ErrorOf(const nlohmann::json& result, const nlohmann::json& gt) {
  try {
    EvaluateSequence(result, "RESULT.json", gt, "GT.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Evaluation, MismatchedInputsAreInputErrorsNamingTheFile) {
  const nlohmann::json gt = MakeGt(1);
  nlohmann::json more = MakeResult(gt, {});
  more["frames"].push_back(more["frames"][0]);
  EXPECT_EQ(ErrorOf(more, gt), "RESULT.json: has 4 frames, GT.json has 3");
  nlohmann::json fewer = MakeResult(gt, {});
  fewer["frames"].erase(fewer["frames"].size() - 1);  // fit --frames 2: compared on 2 frames
  EXPECT_EQ(EvaluateSequence(fewer, "RESULT.json", gt, "GT.json").frames, 2);

  nlohmann::json other_model = MakeResult(gt, {});  // cross-model fits are evaluated
  other_model["model"] = "makehuman:/somewhere";
  EXPECT_TRUE(EvaluateSequence(other_model, "RESULT.json", gt, "GT.json").cross_model);

  nlohmann::json missing_joint = MakeResult(gt, {});
  missing_joint["frames"][1]["joints_camera"].erase("left_knee");
  EXPECT_NE(ErrorOf(missing_joint, gt).find("RESULT.json: frames[1].joints_camera"),
            std::string::npos);

  nlohmann::json renamed_joint = MakeResult(gt, {});
  renamed_joint["frames"][1]["joints_camera"].erase("left_knee");
  renamed_joint["frames"][1]["joints_camera"]["knee"] = {0, 0, 0};
  EXPECT_NE(ErrorOf(renamed_joint, gt).find("missing frames[1].joints_camera.left_knee"),
            std::string::npos);

  nlohmann::json nan_joint = MakeResult(gt, {});
  nan_joint["frames"][0]["joints_camera"]["head"][1] = nullptr;  // how JSON writes NaN
  EXPECT_EQ(ErrorOf(nan_joint, gt),
            "RESULT.json: frames[0].joints_camera.head[1] is not a finite number");

  nlohmann::json shifted = MakeResult(gt, {});
  shifted["frames"][2]["index"] = 5;
  EXPECT_NE(ErrorOf(shifted, gt).find("RESULT.json: frames[2] is frame 5"), std::string::npos);

  nlohmann::json partial = MakeResult(gt, {});
  partial["measurements_cm"] = {{"chest", 90.0}};
  EXPECT_NE(ErrorOf(partial, gt).find("RESULT.json: missing \"waist\""), std::string::npos);

  EXPECT_NE(ErrorOf(nlohmann::json::array(), gt).find("RESULT.json: missing \"model\""),
            std::string::npos);
}

TEST(Evaluation, FoldersReadResultAndGroundTruthFiles) {
  const testing::TempFolder folder;
  const auto seq = folder.path() / "seq";
  const auto res = folder.path() / "res";
  std::filesystem::create_directories(seq / "gt");
  std::filesystem::create_directories(res);
  const nlohmann::json gt = MakeGt(1);
  std::ofstream(seq / "gt" / "gt.json") << gt.dump();

  try {
    EvaluateSequenceFolders(res.string(), seq.string());
    ADD_FAILURE() << "no error for a missing result.json";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((res / "result.json").string()), std::string::npos);
  }
  std::ofstream(res / "result.json") << "{\"model\": ";
  try {
    EvaluateSequenceFolders(res.string(), seq.string());
    ADD_FAILURE() << "no error for bad JSON";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad JSON"), std::string::npos) << e.what();
  }
  std::ofstream(res / "result.json") << MakeResult(gt, {}).dump();
  const SequenceEvaluation s = EvaluateSequenceFolders(res.string(), seq.string());
  EXPECT_EQ(s.result_file, (res / "result.json").string());
  EXPECT_NEAR(s.joints.max_cm, 12.0, 1e-9);
}

// A gt.json whose "subject" nests 100,000 levels (200 KB) overflowed the stack where the subject
// is dumped into the repeatability key; nesting is now limited on read (core/json_file.h).
TEST(Evaluation, DeeplyNestedJsonIsAnInputErrorNotAStackOverflow) {
  const testing::TempFolder folder;
  const auto seq = folder.path() / "seq";
  std::filesystem::create_directories(seq / "gt");
  const nlohmann::json gt = MakeGt(1);
  std::ofstream(folder.path() / "result.json") << MakeResult(gt, {}).dump();
  nlohmann::json shallow = gt;
  shallow.erase("subject");
  std::string text = shallow.dump();
  text.insert(1, "\"subject\": " + std::string(100000, '[') + std::string(100000, ']') + ", ");
  std::ofstream(seq / "gt" / "gt.json") << text;
  try {
    EvaluateSequenceFolders((folder.path() / "result.json").string(), seq.string());
    ADD_FAILURE() << "no error for a gt.json nested 100,000 deep";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gt.json: JSON nested deeper than 64 levels"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bodies
