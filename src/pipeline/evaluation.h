#pragma once
// Accuracy of fitted results against simulator ground truth (`bodies eval`, DESIGN.md "How we
// judge accuracy and speed"): per sequence, the error of each body measurement and the 3D error of
// the 15 tracker joints; over sequences, the ISO 20685-1 test of each measurement's mean error and
// the repeatability of the paper's Table 1 (standard deviation over sequences of one subject).
//
// Measurements and their errors are in centimetres, as in result.json and gt.json; every field
// carries its unit in its name.

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace bodies {

// ---------------------------------------------------------------------------------------------
// Small statistics.

// Arithmetic mean; `values` must not be empty.
double Mean(std::span<const double> values);

// Sample standard deviation (n - 1 in the denominator); needs at least two values.
double SampleStandardDeviation(std::span<const double> values);

// Percentile by linear interpolation between order statistics (Hyndman & Fan type 7, the default
// of NumPy and R): rank (n - 1) * percent / 100 from the smallest. percent in [0, 100]; `values`
// must not be empty.
double Percentile(std::vector<double> values, double percent);

// Quantile of Student's t distribution with `degrees_of_freedom` >= 1: the t with
// P(T <= t) = probability, probability in (0, 1). Inverts the CDF, written with the regularized
// incomplete beta function, by bisection to a relative 1e-12; valid for any degrees of freedom
// (it tends to the normal quantile as they grow).
double StudentTQuantile(double probability, int degrees_of_freedom);

struct Interval {
  double low = 0.0;
  double high = 0.0;
};

// Two-sided confidence interval of the mean of `values` at `level` (e.g. 0.95): mean +- t * s /
// sqrt(n), t the Student quantile with n - 1 degrees of freedom. nullopt for fewer than two
// values (a single sample says nothing about its spread).
std::optional<Interval> MeanConfidenceInterval(std::span<const double> values, double level);

// ---------------------------------------------------------------------------------------------
// Evaluation.

struct EvaluationOptions {
  // ISO 20685-1: the confidence interval of the mean error is taken at 95 %.
  double confidence = 0.95;
  // ISO 20685-1 maximal allowed mean error of large girths (chest, waist, hips, thigh), mm.
  double large_girth_limit_mm = 9.0;
  // ISO 20685-1 maximal allowed mean error of small girths (upper arm), mm.
  double small_girth_limit_mm = 4.0;

  void Check() const;
};

// The measurements evaluated, in the order they are reported (keys of "measurements_cm").
const std::vector<std::string>& EvaluatedMeasurementNames();

// The ISO 20685-1 limit on the mean error of measurement `name`, cm; nullopt where the standard
// sets none that DESIGN.md adopts (height is reported only).
std::optional<double> IsoLimitCm(const std::string& name, const EvaluationOptions& options);

struct MeasurementError {
  std::string name;
  double fitted_cm = 0.0;
  double true_cm = 0.0;
  double error_cm = 0.0;  // fitted - true
  // false: the fit reported the measurement unavailable (null: its site never in view); it
  // enters no accuracy or repeatability figure.
  bool available = true;
};

struct JointError {
  std::string name;
  double mean_cm = 0.0;
};

// 3D joint errors |fitted - true| over frames and joints.
struct JointErrorSummary {
  int samples = 0;  // frames * joints
  double mean_cm = 0.0;
  double p95_cm = 0.0;  // Percentile(.., 95)
  double max_cm = 0.0;
  std::vector<JointError> per_joint;  // mean over frames, in gt.json's joint order
};

// A sequence in which the subject leaves the view or is hidden by someone passing (gt frames[]
// carry subject_visible, the share of their body in view and not hidden; sim/simulator.h):
// whether the frames without them were reported lost and kept out of the shape, and how soon
// tracking came back once they were in view again.
struct PresenceEvaluation {
  static constexpr double kAbsentShare = 0.25;   // below: the frame is without the subject
  static constexpr double kPresentShare = 0.95;  // at least: the subject is in view
  static constexpr double kTrackedCm = 5.0;      // a frame's mean joint error, tracked again
  int absent_frames = 0;
  int absent_reported_lost = 0;   // of those, result frames with "tracked": false
  int absent_used_for_shape = 0;  // of those, result frames with "used_for_shape": true
  int present_frames = 0;         // the joint errors are over these frames alone
  // Per return (the first frame in view after absent ones): frames until one is tracked with
  // a mean joint error within kTrackedCm; -1 when none was before the sequence ended.
  std::vector<int> reacquire_frames;
};

struct SequenceEvaluation {
  std::string result_file;  // the result.json read
  std::string gt_file;      // the gt/gt.json read
  std::string subject;      // repeatability key: gt "model" + the JSON of gt "subject"
  int frames = 0;
  bool cross_model = false;  // the result's model is not the one that rendered the sequence
  // Empty when the result has no "measurements_cm" (a --track-only fit): joints only.
  std::vector<MeasurementError> measurements;
  JointErrorSummary joints;
  std::vector<double> joint_errors_cm;         // every sample, frame-major, for pooled statistics
  std::optional<PresenceEvaluation> presence;  // leaving / crossing sequences only
};

// Compares one parsed result.json with the parsed gt.json of its sequence; the file names are for
// messages. InputError naming the file when a key is missing or malformed, the frame counts or
// indices differ, the models differ, or a frame's joints are not the ground truth's joints.
// `truth_key` names gt.json's measurements to compare with: "measurements_cm" (the body) or
// "measurements_outer_cm" (a loose layer's outer surface, what a scanner measures over clothes).
SequenceEvaluation EvaluateSequence(const nlohmann::json& result, const std::string& result_file,
                                    const nlohmann::json& gt, const std::string& gt_file,
                                    const std::string& truth_key = "measurements_cm");

// Same, reading RESULT/result.json (or RESULT itself when it is a file) and SEQ/gt/gt.json.
SequenceEvaluation EvaluateSequenceFolders(const std::string& result, const std::string& sequence,
                                           const std::string& truth_key = "measurements_cm");

enum class IsoVerdict {
  kPass,        // the whole confidence interval lies within +-limit
  kFail,        // some of it lies outside
  kNoInterval,  // fewer than two sequences: no interval, no verdict
  kNoLimit,     // the measurement has no limit (height)
};
const char* ToString(IsoVerdict verdict);

// The ISO 20685-1 test: pass when the interval lies within [-limit, +limit].
IsoVerdict IsoTest(const std::optional<Interval>& interval_cm, std::optional<double> limit_cm);

struct MeasurementAccuracy {
  std::string name;
  int sequences = 0;
  double mean_error_cm = 0.0;
  std::optional<Interval> mean_error_interval_cm;  // at EvaluationOptions::confidence
  double mean_absolute_error_cm = 0.0;
  std::optional<double> iso_limit_cm;
  IsoVerdict verdict = IsoVerdict::kNoInterval;
};

struct MeasurementSpread {
  std::string name;
  double mean_cm = 0.0;
  double standard_deviation_cm = 0.0;
};

// One subject seen in two or more sequences (paper Table 1: mu and sigma per measurement).
struct RepeatabilityGroup {
  std::string subject;
  std::vector<int> sequences;  // indices into Evaluation::sequences
  std::vector<MeasurementSpread> measurements;
  // Mean sigma over the girths (height left out, as Table 1 averages its five girths).
  double mean_standard_deviation_cm = 0.0;
};

struct Evaluation {
  EvaluationOptions options;
  std::vector<SequenceEvaluation> sequences;
  int sequences_with_measurements = 0;
  std::vector<MeasurementAccuracy> accuracy;  // empty when no result has measurements
  JointErrorSummary joints;                   // pooled over every sequence
  std::vector<RepeatabilityGroup> repeatability;
  std::optional<double> mean_standard_deviation_cm;  // over groups ("total avg sigma")
  std::vector<std::string> notes;                    // what could not be evaluated, and why
};

// Accuracy and repeatability over sequences evaluated by EvaluateSequence.
Evaluation Evaluate(std::vector<SequenceEvaluation> sequences, const EvaluationOptions& options);

// The machine-readable report (format "bodies-eval/1").
nlohmann::json EvaluationToJson(const Evaluation& evaluation);

// The same as readable text tables (one line per row, ending in a newline).
std::string EvaluationTable(const Evaluation& evaluation);

}  // namespace bodies
