#include "pipeline/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/error.h"
#include "core/json_file.h"
#include "model/body_model.h"

namespace bodies {
namespace {

// --- Student's t ---------------------------------------------------------------------------

// Continued fraction of the regularized incomplete beta function (DLMF 8.17.22), evaluated by the
// modified Lentz method; converges quickly for x < (a + 1) / (a + b + 2).
constexpr int kBetaMaxTerms = 10000;
constexpr double kBetaEpsilon = 1e-15;
constexpr double kLentzTiny = 1e-300;

double IncompleteBetaFraction(double a, double b, double x) {
  double c = 1.0;
  double d = 0.0;
  double f = 1.0;
  for (int j = 1; j <= kBetaMaxTerms; ++j) {
    const int m = j / 2;
    // d_{2m+1} = -(a+m)(a+b+m) x / ((a+2m)(a+2m+1)),  d_{2m} = m(b-m) x / ((a+2m-1)(a+2m)).
    const double coefficient = j % 2 == 1
                                   ? -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
                                   : m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
    d = 1.0 + coefficient * d;
    if (std::abs(d) < kLentzTiny) d = kLentzTiny;
    c = 1.0 + coefficient / c;
    if (std::abs(c) < kLentzTiny) c = kLentzTiny;
    d = 1.0 / d;
    const double delta = c * d;
    f *= delta;
    if (std::abs(delta - 1.0) < kBetaEpsilon) break;
  }
  return f;
}

// I_x(a, b), the regularized incomplete beta function, for x in [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  if (x > (a + 1.0) / (a + b + 2.0)) return 1.0 - RegularizedIncompleteBeta(b, a, 1.0 - x);
  const double log_front =
      a * std::log(x) + b * std::log1p(-x) + std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b);
  return std::exp(log_front) / (a * IncompleteBetaFraction(a, b, x));
}

// P(T > t) for t >= 0: I_{nu / (nu + t^2)}(nu / 2, 1 / 2) / 2.
double StudentTUpperTail(double t, double nu) {
  return 0.5 * RegularizedIncompleteBeta(0.5 * nu, 0.5, nu / (nu + t * t));
}

constexpr double kQuantileRelativeTolerance = 1e-12;
constexpr int kQuantileMaxBisections = 400;

// --- JSON access with one-line errors naming the file ----------------------------------------

const nlohmann::json& Member(const nlohmann::json& object, const std::string& key,
                             const std::string& file, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    ThrowInputError(file, "missing \"" + key + "\"" + (where.empty() ? "" : " in " + where));
  }
  return object[key];
}

std::string MemberString(const nlohmann::json& object, const std::string& key,
                         const std::string& file) {
  const nlohmann::json& value = Member(object, key, file, "");
  if (!value.is_string()) ThrowInputError(file, "\"" + key + "\" is not a string");
  return value.get<std::string>();
}

double FiniteNumber(const nlohmann::json& value, const std::string& file,
                    const std::string& where) {
  if (!value.is_number() || !std::isfinite(value.get<double>())) {
    ThrowInputError(file, where + " is not a finite number");
  }
  return value.get<double>();
}

long FrameIndex(const nlohmann::json& frame, const std::string& file, const std::string& where) {
  const nlohmann::json& index = Member(frame, "index", file, where);
  if (!index.is_number_integer()) ThrowInputError(file, where + ".index is not an integer");
  return index.get<long>();
}

// Table 1 averages sigma over its girths; height is reported beside them.
bool IsGirth(const std::string& name) { return name != "height"; }

struct Point3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

Point3 ReadPoint(const nlohmann::json& value, const std::string& file, const std::string& where) {
  if (!value.is_array() || value.size() != 3) {
    ThrowInputError(file, where + " is not an [x, y, z] array");
  }
  return {FiniteNumber(value[0], file, where + "[0]"), FiniteNumber(value[1], file, where + "[1]"),
          FiniteNumber(value[2], file, where + "[2]")};
}

const nlohmann::json& FramesOf(const nlohmann::json& document, const std::string& file) {
  const nlohmann::json& frames = Member(document, "frames", file, "");
  if (!frames.is_array()) ThrowInputError(file, "\"frames\" is not an array");
  return frames;
}

// The joint names of a gt frame, tracker joints first in TrackerJointNames() order (the order a
// reader expects), any others after them.
std::vector<std::string> JointNamesOf(const nlohmann::json& joints) {
  std::vector<std::string> names;
  for (const std::string& name : TrackerJointNames()) {
    if (joints.contains(name)) names.push_back(name);
  }
  for (const auto& [name, value] : joints.items()) {
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

constexpr double kCmPerM = 100.0;
constexpr double kCmPerMm = 0.1;
constexpr double kJointPercentile = 95.0;

JointErrorSummary Summarize(const std::vector<double>& errors_cm,
                            std::vector<JointError> per_joint) {
  JointErrorSummary summary;
  summary.samples = static_cast<int>(errors_cm.size());
  summary.per_joint = std::move(per_joint);
  if (errors_cm.empty()) return summary;
  summary.mean_cm = Mean(errors_cm);
  summary.p95_cm = Percentile(errors_cm, kJointPercentile);
  summary.max_cm = *std::max_element(errors_cm.begin(), errors_cm.end());
  return summary;
}

// --- formatting ------------------------------------------------------------------------------

__attribute__((format(printf, 2, 3))) void Appendf(std::string& out, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list sizing;
  va_copy(sizing, args);
  const int n = std::vsnprintf(nullptr, 0, format, sizing);
  va_end(sizing);
  if (n > 0) {
    const std::size_t start = out.size();
    out.resize(start + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(out.data() + start, static_cast<std::size_t>(n) + 1, format, args);
    out.resize(start + static_cast<std::size_t>(n));
  }
  va_end(args);
}

nlohmann::json OptionalJson(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json JointsJson(const JointErrorSummary& joints) {
  nlohmann::json per_joint = nlohmann::json::object();
  for (const JointError& j : joints.per_joint) per_joint[j.name] = j.mean_cm;
  return {{"samples", joints.samples},
          {"mean", joints.mean_cm},
          {"p95", joints.p95_cm},
          {"max", joints.max_cm},
          {"per_joint_mean", per_joint}};
}

nlohmann::json PresenceJson(const std::optional<PresenceEvaluation>& presence) {
  if (!presence) return nullptr;
  return {{"absent_frames", presence->absent_frames},
          {"absent_reported_lost", presence->absent_reported_lost},
          {"absent_used_for_shape", presence->absent_used_for_shape},
          {"present_frames", presence->present_frames},
          {"reacquire_frames", presence->reacquire_frames}};
}

void AppendJoints(std::string& out, const JointErrorSummary& joints, bool per_joint) {
  Appendf(out, "  joint error (cm): mean %.2f  p95 %.2f  max %.2f  over %d samples\n",
          joints.mean_cm, joints.p95_cm, joints.max_cm, joints.samples);
  if (!per_joint) return;
  for (const JointError& j : joints.per_joint) {
    Appendf(out, "    %-16s mean %6.2f\n", j.name.c_str(), j.mean_cm);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

double Mean(std::span<const double> values) {
  BODIES_CHECK(!values.empty(), "mean of no values");
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double SampleStandardDeviation(std::span<const double> values) {
  BODIES_CHECK(values.size() >= 2, "a sample standard deviation needs two values");
  const double mean = Mean(values);
  double sum_sq = 0.0;
  for (const double v : values) sum_sq += (v - mean) * (v - mean);
  return std::sqrt(sum_sq / static_cast<double>(values.size() - 1));
}

double Percentile(std::vector<double> values, double percent) {
  BODIES_CHECK(!values.empty(), "percentile of no values");
  BODIES_CHECK(percent >= 0.0 && percent <= 100.0, "percent outside [0, 100]");
  std::sort(values.begin(), values.end());
  const double rank = static_cast<double>(values.size() - 1) * percent / 100.0;
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = rank - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

double StudentTQuantile(double probability, int degrees_of_freedom) {
  BODIES_CHECK(probability > 0.0 && probability < 1.0, "probability outside (0, 1)");
  BODIES_CHECK(degrees_of_freedom >= 1, "Student t needs at least one degree of freedom");
  if (probability < 0.5) return -StudentTQuantile(1.0 - probability, degrees_of_freedom);
  const double tail = 1.0 - probability;
  const double nu = degrees_of_freedom;
  double low = 0.0;
  double high = 1.0;
  while (StudentTUpperTail(high, nu) > tail) high *= 2.0;
  for (int i = 0; i < kQuantileMaxBisections && high - low > kQuantileRelativeTolerance * high;
       ++i) {
    const double middle = 0.5 * (low + high);
    (StudentTUpperTail(middle, nu) > tail ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

std::optional<Interval> MeanConfidenceInterval(std::span<const double> values, double level) {
  BODIES_CHECK(level > 0.0 && level < 1.0, "confidence level outside (0, 1)");
  if (values.size() < 2) return std::nullopt;
  const double n = static_cast<double>(values.size());
  const double t = StudentTQuantile(0.5 * (1.0 + level), static_cast<int>(values.size()) - 1);
  const double half_width = t * SampleStandardDeviation(values) / std::sqrt(n);
  const double mean = Mean(values);
  return Interval{mean - half_width, mean + half_width};
}

// ---------------------------------------------------------------------------------------------

void EvaluationOptions::Check() const {
  BODIES_CHECK(confidence > 0.0 && confidence < 1.0, "confidence outside (0, 1)");
  BODIES_CHECK(large_girth_limit_mm > 0.0 && small_girth_limit_mm > 0.0, "limits must be > 0");
}

const std::vector<std::string>& EvaluatedMeasurementNames() {
  static const std::vector<std::string> names = {"chest", "waist",     "hips",
                                                 "thigh", "upper_arm", "height"};
  return names;
}

std::optional<double> IsoLimitCm(const std::string& name, const EvaluationOptions& options) {
  if (name == "chest" || name == "waist" || name == "hips" || name == "thigh") {
    return kCmPerMm * options.large_girth_limit_mm;
  }
  if (name == "upper_arm") return kCmPerMm * options.small_girth_limit_mm;
  return std::nullopt;
}

SequenceEvaluation EvaluateSequence(const nlohmann::json& result, const std::string& result_file,
                                    const nlohmann::json& gt, const std::string& gt_file,
                                    const std::string& truth_key) {
  SequenceEvaluation out;
  out.result_file = result_file;
  out.gt_file = gt_file;

  const std::string result_model = MemberString(result, "model", result_file);
  const std::string gt_model = MemberString(gt, "model", gt_file);
  // A fit with another model than the one that rendered the sequence (the cross-model
  // evaluation) is compared all the same: joints and measurements are model-independent.
  out.cross_model = result_model != gt_model;
  out.subject = gt_model + " " + Member(gt, "subject", gt_file, "").dump();

  const nlohmann::json& result_frames = FramesOf(result, result_file);
  const nlohmann::json& gt_frames = FramesOf(gt, gt_file);
  // A fit of the first N frames (fit --frames N) is compared on those.
  if (result_frames.size() > gt_frames.size() || result_frames.empty()) {
    ThrowInputError(result_file, "has " + std::to_string(result_frames.size()) + " frames, " +
                                     gt_file + " has " + std::to_string(gt_frames.size()));
  }
  out.frames = static_cast<int>(result_frames.size());

  // --- presence (leaving / crossing): which frames show the subject ---
  std::vector<double> visible;  // per result frame; empty when gt has no subject_visible
  if (gt_frames[0].contains("subject_visible")) {
    out.presence.emplace();
    for (std::size_t f = 0; f < result_frames.size(); ++f) {
      const std::string where = "frames[" + std::to_string(f) + "].subject_visible";
      visible.push_back(
          FiniteNumber(Member(gt_frames[f], "subject_visible", gt_file, where), gt_file, where));
    }
  }
  const auto present = [&](std::size_t f) {
    return visible.empty() || visible[f] >= PresenceEvaluation::kPresentShare;
  };
  std::vector<double> frame_errors_cm(result_frames.size(), 0.0);
  int frames_scored = 0;

  // --- joints ---
  std::vector<std::string> joint_names;
  std::vector<double> joint_sums_cm;
  out.joint_errors_cm.reserve(result_frames.size() * TrackerJointNames().size());
  for (std::size_t f = 0; f < result_frames.size(); ++f) {
    const std::string where = "frames[" + std::to_string(f) + "]";
    const nlohmann::json& gt_frame = gt_frames[f];
    const nlohmann::json& result_frame = result_frames[f];
    const long gt_index = FrameIndex(gt_frame, gt_file, where);
    const long result_index = FrameIndex(result_frame, result_file, where);
    if (gt_index != result_index) {
      ThrowInputError(result_file, where + " is frame " + std::to_string(result_index) + ", " +
                                       gt_file + " has frame " + std::to_string(gt_index));
    }
    const nlohmann::json& gt_joints = Member(gt_frame, "joints_camera", gt_file, where);
    const nlohmann::json& result_joints = Member(result_frame, "joints_camera", result_file, where);
    if (!gt_joints.is_object() || gt_joints.empty()) {
      ThrowInputError(gt_file, where + ".joints_camera is not an object of joints");
    }
    if (f == 0) {
      joint_names = JointNamesOf(gt_joints);
      joint_sums_cm.assign(joint_names.size(), 0.0);
    }
    if (!result_joints.is_object() || result_joints.size() != joint_names.size()) {
      ThrowInputError(result_file, where + ".joints_camera does not hold the " +
                                       std::to_string(joint_names.size()) + " joints of " +
                                       gt_file);
    }
    for (std::size_t j = 0; j < joint_names.size(); ++j) {
      const std::string& name = joint_names[j];
      const std::string joint_where = where + ".joints_camera." + name;
      if (!gt_joints.contains(name)) ThrowInputError(gt_file, "missing " + joint_where);
      if (!result_joints.contains(name)) {
        ThrowInputError(result_file, "missing " + joint_where + " (" + gt_file + " has it)");
      }
      const Point3 t = ReadPoint(gt_joints[name], gt_file, joint_where);
      const Point3 r = ReadPoint(result_joints[name], result_file, joint_where);
      const double error_cm = kCmPerM * std::hypot(r.x - t.x, r.y - t.y, r.z - t.z);
      frame_errors_cm[f] += error_cm / static_cast<double>(joint_names.size());
      if (!present(f)) continue;  // a joint out of view or hidden has no error to score
      out.joint_errors_cm.push_back(error_cm);
      joint_sums_cm[j] += error_cm;
    }
    frames_scored += present(f);
  }
  std::vector<JointError> per_joint;
  for (std::size_t j = 0; j < joint_names.size(); ++j) {
    per_joint.push_back({joint_names[j], joint_sums_cm[j] / std::max(frames_scored, 1)});
  }
  out.joints = Summarize(out.joint_errors_cm, std::move(per_joint));
  if (out.presence) {
    PresenceEvaluation& p = *out.presence;
    const auto flag = [&](std::size_t f, const char* key) {
      const nlohmann::json& frame = result_frames[f];
      if (!frame.contains(key) || !frame[key].is_boolean()) {
        ThrowInputError(result_file, "frames[" + std::to_string(f) + "]." + key +
                                         " is missing or not a boolean (a fit before it existed?)");
      }
      return frame[key].get<bool>();
    };
    bool absent_before = false;
    for (std::size_t f = 0; f < result_frames.size(); ++f) {
      if (visible[f] < PresenceEvaluation::kAbsentShare) {
        ++p.absent_frames;
        p.absent_reported_lost += !flag(f, "tracked");
        p.absent_used_for_shape += flag(f, "used_for_shape");
        absent_before = true;
      } else if (present(f)) {
        ++p.present_frames;
        if (absent_before) {
          absent_before = false;
          int delay = -1;
          for (std::size_t g = f; g < result_frames.size(); ++g) {
            if (flag(g, "tracked") && frame_errors_cm[g] <= PresenceEvaluation::kTrackedCm) {
              delay = static_cast<int>(g - f);
              break;
            }
          }
          p.reacquire_frames.push_back(delay);
        }
      }
    }
  }

  // --- measurements (absent from --track-only results) ---
  if (result.contains("measurements_cm") && !result["measurements_cm"].is_null()) {
    const nlohmann::json& fitted = result["measurements_cm"];
    const nlohmann::json& truth = Member(gt, truth_key, gt_file, "");
    for (const std::string& name : EvaluatedMeasurementNames()) {
      MeasurementError m;
      m.name = name;
      // null: the fit never saw the site (measurements_unavailable says why); nothing to score.
      if (fitted.contains(name) && fitted[name].is_null()) {
        m.available = false;
        out.measurements.push_back(m);
        continue;
      }
      m.fitted_cm = FiniteNumber(Member(fitted, name, result_file, "measurements_cm"), result_file,
                                 "measurements_cm." + name);
      m.true_cm =
          FiniteNumber(Member(truth, name, gt_file, truth_key), gt_file, truth_key + "." + name);
      m.error_cm = m.fitted_cm - m.true_cm;
      out.measurements.push_back(m);
    }
  }
  return out;
}

SequenceEvaluation EvaluateSequenceFolders(const std::string& result, const std::string& sequence,
                                           const std::string& truth_key) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string result_file =
      fs::is_directory(result, ec) ? (fs::path(result) / "result.json").string() : result;
  const std::string gt_file = (fs::path(sequence) / "gt" / "gt.json").string();
  const nlohmann::json result_json = ReadJsonFile(result_file, "result file");
  const nlohmann::json gt_json = ReadJsonFile(gt_file, "ground truth (a simulated sequence)");
  return EvaluateSequence(result_json, result_file, gt_json, gt_file, truth_key);
}

const char* ToString(IsoVerdict verdict) {
  switch (verdict) {
    case IsoVerdict::kPass:
      return "pass";
    case IsoVerdict::kFail:
      return "fail";
    case IsoVerdict::kNoInterval:
      return "no interval";
    case IsoVerdict::kNoLimit:
      return "no limit";
  }
  return "?";
}

IsoVerdict IsoTest(const std::optional<Interval>& interval_cm, std::optional<double> limit_cm) {
  if (!limit_cm) return IsoVerdict::kNoLimit;
  if (!interval_cm) return IsoVerdict::kNoInterval;
  return interval_cm->low >= -*limit_cm && interval_cm->high <= *limit_cm ? IsoVerdict::kPass
                                                                          : IsoVerdict::kFail;
}

Evaluation Evaluate(std::vector<SequenceEvaluation> sequences, const EvaluationOptions& options) {
  options.Check();
  Evaluation out;
  out.options = options;
  out.sequences = std::move(sequences);
  const int count = static_cast<int>(out.sequences.size());

  // --- pooled joint errors ---
  std::vector<double> pooled_cm;
  std::map<std::string, std::pair<double, int>> joint_sums;  // name -> (sum of cm, samples)
  std::vector<std::string> joint_order;
  for (const SequenceEvaluation& s : out.sequences) {
    pooled_cm.insert(pooled_cm.end(), s.joint_errors_cm.begin(), s.joint_errors_cm.end());
    for (const JointError& j : s.joints.per_joint) {
      auto [it, inserted] = joint_sums.try_emplace(j.name, 0.0, 0);
      if (inserted) joint_order.push_back(j.name);
      it->second.first += j.mean_cm * s.frames;
      it->second.second += s.frames;
    }
  }
  std::vector<JointError> per_joint;
  for (const std::string& name : joint_order) {
    const auto& [sum, samples] = joint_sums[name];
    per_joint.push_back({name, samples > 0 ? sum / samples : 0.0});
  }
  out.joints = Summarize(pooled_cm, std::move(per_joint));

  // --- accuracy (ISO 20685-1) ---
  std::vector<int> measured;
  for (int i = 0; i < count; ++i) {
    if (!out.sequences[i].measurements.empty()) measured.push_back(i);
  }
  out.sequences_with_measurements = static_cast<int>(measured.size());
  if (measured.empty()) {
    out.notes.push_back(
        "no result has measurements_cm (track-only fits): joint errors only, no accuracy or "
        "repeatability of measurements");
    return out;
  }
  if (static_cast<int>(measured.size()) < count) {
    out.notes.push_back(std::to_string(count - static_cast<int>(measured.size())) + " of " +
                        std::to_string(count) +
                        " results have no measurements_cm: their joints only are evaluated");
  }
  if (measured.size() == 1) {
    out.notes.push_back(
        "one sequence with measurements: no confidence interval (it needs two or more), so no "
        "ISO 20685-1 verdict");
  }
  const std::vector<std::string>& names = EvaluatedMeasurementNames();
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::vector<double> errors_cm;
    std::vector<double> absolute_cm;
    for (const int i : measured) {
      if (!out.sequences[i].measurements[k].available) continue;
      errors_cm.push_back(out.sequences[i].measurements[k].error_cm);
      absolute_cm.push_back(std::abs(errors_cm.back()));
    }
    if (errors_cm.empty()) continue;  // unavailable in every result
    MeasurementAccuracy a;
    a.name = names[k];
    a.sequences = static_cast<int>(errors_cm.size());
    a.mean_error_cm = Mean(errors_cm);
    a.mean_error_interval_cm = MeanConfidenceInterval(errors_cm, options.confidence);
    a.mean_absolute_error_cm = Mean(absolute_cm);
    a.iso_limit_cm = IsoLimitCm(a.name, options);
    a.verdict = IsoTest(a.mean_error_interval_cm, a.iso_limit_cm);
    out.accuracy.push_back(a);
  }

  // --- repeatability (paper Table 1), subjects in order of first appearance ---
  std::vector<RepeatabilityGroup> groups;
  for (const int i : measured) {
    auto it = std::find_if(groups.begin(), groups.end(), [&](const RepeatabilityGroup& g) {
      return g.subject == out.sequences[i].subject;
    });
    if (it == groups.end()) {
      groups.push_back({out.sequences[i].subject, {}, {}, 0.0});
      it = groups.end() - 1;
    }
    it->sequences.push_back(i);
  }
  std::vector<double> group_means_cm;
  for (RepeatabilityGroup& g : groups) {
    if (g.sequences.size() < 2) continue;
    std::vector<double> girth_sd_cm;
    for (std::size_t k = 0; k < names.size(); ++k) {
      std::vector<double> values_cm;
      for (const int i : g.sequences)
        if (out.sequences[i].measurements[k].available)
          values_cm.push_back(out.sequences[i].measurements[k].fitted_cm);
      if (values_cm.size() < 2) continue;
      const MeasurementSpread spread{names[k], Mean(values_cm), SampleStandardDeviation(values_cm)};
      if (IsGirth(names[k])) girth_sd_cm.push_back(spread.standard_deviation_cm);
      g.measurements.push_back(spread);
    }
    if (girth_sd_cm.empty()) continue;
    g.mean_standard_deviation_cm = Mean(girth_sd_cm);
    group_means_cm.push_back(g.mean_standard_deviation_cm);
    out.repeatability.push_back(std::move(g));
  }
  if (group_means_cm.empty()) {
    out.notes.push_back("no subject has two or more sequences with measurements: no repeatability");
  } else {
    out.mean_standard_deviation_cm = Mean(group_means_cm);
  }
  return out;
}

nlohmann::json EvaluationToJson(const Evaluation& evaluation) {
  nlohmann::json sequences = nlohmann::json::array();
  for (const SequenceEvaluation& s : evaluation.sequences) {
    nlohmann::json measurements = nullptr;
    if (!s.measurements.empty()) {
      measurements = nlohmann::json::object();
      for (const MeasurementError& m : s.measurements) {
        measurements[m.name] = m.available ? nlohmann::json{{"fitted", m.fitted_cm},
                                                            {"true", m.true_cm},
                                                            {"error", m.error_cm}}
                                           : nlohmann::json(nullptr);
      }
    }
    sequences.push_back({{"result", s.result_file},
                         {"gt", s.gt_file},
                         {"subject", s.subject},
                         {"frames", s.frames},
                         {"cross_model", s.cross_model},
                         {"measurements_cm", measurements},
                         {"joints_cm", JointsJson(s.joints)},
                         {"presence", PresenceJson(s.presence)}});
  }
  nlohmann::json accuracy = nlohmann::json::object();
  for (const MeasurementAccuracy& a : evaluation.accuracy) {
    const nlohmann::json interval =
        a.mean_error_interval_cm
            ? nlohmann::json::array({a.mean_error_interval_cm->low, a.mean_error_interval_cm->high})
            : nlohmann::json(nullptr);
    accuracy[a.name] = {{"sequences", a.sequences},
                        {"mean_error", a.mean_error_cm},
                        {"mean_error_interval", interval},
                        {"mean_absolute_error", a.mean_absolute_error_cm},
                        {"iso_limit", OptionalJson(a.iso_limit_cm)},
                        {"verdict", ToString(a.verdict)}};
  }
  nlohmann::json groups = nlohmann::json::array();
  for (const RepeatabilityGroup& g : evaluation.repeatability) {
    nlohmann::json mean = nlohmann::json::object();
    nlohmann::json sd = nlohmann::json::object();
    for (const MeasurementSpread& m : g.measurements) {
      mean[m.name] = m.mean_cm;
      sd[m.name] = m.standard_deviation_cm;
    }
    groups.push_back({{"subject", g.subject},
                      {"sequences", g.sequences},
                      {"mean_cm", mean},
                      {"standard_deviation_cm", sd},
                      {"mean_standard_deviation_cm", g.mean_standard_deviation_cm}});
  }
  return {{"format", "bodies-eval/1"},
          {"confidence", evaluation.options.confidence},
          {"sequences", sequences},
          {"sequences_with_measurements", evaluation.sequences_with_measurements},
          {"accuracy_cm", accuracy},
          {"joints_cm", JointsJson(evaluation.joints)},
          {"repeatability",
           {{"groups", groups},
            {"mean_standard_deviation_cm", OptionalJson(evaluation.mean_standard_deviation_cm)}}},
          {"notes", evaluation.notes}};
}

std::string EvaluationTable(const Evaluation& evaluation) {
  std::string out;
  const int count = static_cast<int>(evaluation.sequences.size());
  for (int i = 0; i < count; ++i) {
    const SequenceEvaluation& s = evaluation.sequences[i];
    Appendf(out, "Sequence %d: %s against %s (%d frames)\n", i + 1, s.result_file.c_str(),
            s.gt_file.c_str(), s.frames);
    if (s.measurements.empty()) {
      Appendf(out, "  no measurements in the result: joint errors only\n");
    } else {
      Appendf(out, "  %-10s %10s %10s %10s\n", "measure", "fitted cm", "true cm", "error cm");
      for (const MeasurementError& m : s.measurements) {
        if (!m.available) {
          Appendf(out, "  %-10s %10s %10s %10s\n", m.name.c_str(), "n/a", "", "");
          continue;
        }
        Appendf(out, "  %-10s %10.2f %10.2f %+10.2f\n", m.name.c_str(), m.fitted_cm, m.true_cm,
                m.error_cm);
      }
    }
    AppendJoints(out, s.joints, /*per_joint=*/true);
    if (s.presence) {
      const PresenceEvaluation& p = *s.presence;
      Appendf(out,
              "  presence: %d frames without the subject, %d of them reported lost, %d used for "
              "the shape; joint errors over the %d frames in view; back after:",
              p.absent_frames, p.absent_reported_lost, p.absent_used_for_shape, p.present_frames);
      for (const int frames : p.reacquire_frames) {
        if (frames < 0)
          Appendf(out, " never");
        else
          Appendf(out, " %d frames", frames);
      }
      Appendf(out, "%s\n", p.reacquire_frames.empty() ? " (no return)" : "");
    }
  }
  if (count > 1) {
    Appendf(out, "All %d sequences:\n", count);
    AppendJoints(out, evaluation.joints, /*per_joint=*/false);
  }
  if (!evaluation.accuracy.empty()) {
    const double percent = 100.0 * evaluation.options.confidence;
    Appendf(out,
            "Accuracy over %d sequences (ISO 20685-1: the %.0f %% interval of the mean error "
            "within the limit), cm:\n",
            evaluation.sequences_with_measurements, percent);
    Appendf(out, "  %-10s %9s %20s %10s %7s  %s\n", "measure", "mean err", "interval", "mean |err|",
            "limit", "verdict");
    for (const MeasurementAccuracy& a : evaluation.accuracy) {
      char interval[64] = "-";
      if (a.mean_error_interval_cm) {
        std::snprintf(interval, sizeof(interval), "[%+.2f, %+.2f]", a.mean_error_interval_cm->low,
                      a.mean_error_interval_cm->high);
      }
      char limit[32] = "-";
      if (a.iso_limit_cm) std::snprintf(limit, sizeof(limit), "%.2f", *a.iso_limit_cm);
      Appendf(out, "  %-10s %+9.2f %20s %10.2f %7s  %s\n", a.name.c_str(), a.mean_error_cm,
              interval, a.mean_absolute_error_cm, limit, ToString(a.verdict));
    }
  }
  for (const RepeatabilityGroup& g : evaluation.repeatability) {
    Appendf(out, "Repeatability of %s (%zu sequences), cm:\n", g.subject.c_str(),
            g.sequences.size());
    for (const MeasurementSpread& m : g.measurements) {
      Appendf(out, "  %-10s mean %8.2f  sd %6.2f\n", m.name.c_str(), m.mean_cm,
              m.standard_deviation_cm);
    }
    Appendf(out, "  mean sd of the girths %.2f\n", g.mean_standard_deviation_cm);
  }
  if (evaluation.mean_standard_deviation_cm) {
    Appendf(out, "Mean sd over subjects (paper Table 1: 1.10): %.2f cm\n",
            *evaluation.mean_standard_deviation_cm);
  }
  for (const std::string& note : evaluation.notes) Appendf(out, "Note: %s\n", note.c_str());
  return out;
}

}  // namespace bodies
