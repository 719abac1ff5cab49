#include "report/report_page.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_file.h"
#include "pipeline/evaluation.h"
#include "report/base64.h"
#include "report/markup.h"
#include "report/svg_plot.h"
#include "report/viewer_script.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kMillimetresPerMetre = 1000.0;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path.string(), "cannot open");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// A number member, NaN when missing or null.
double NumberOr(const json& object, const char* key) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_number()) return NAN;
  return object[key].get<double>();
}

std::string Text(const json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

// What the page says about each measurement beyond the fitted value.
struct Comparison {
  std::string source;  // where the truth came from, for the page
  std::string note;    // why there is none, when the sequence was given but did not match
  struct Row {
    std::optional<double> true_cm;  // nullopt: the fit has no value (n/a)
    std::optional<double> error_cm;
  };
  std::map<std::string, Row> rows;
  std::map<std::string, std::string> verdicts;  // ISO 20685-1 verdict over the evaluation
  int sequences = 0;                            // sequences behind the verdicts
  std::vector<double> frame_joint_error_cm;     // per result frame; empty: unknown
  std::optional<double> joint_mean_cm;
  std::optional<double> joint_p95_cm;
};

// `gt`: the parsed gt.json, for the truth of the sites the fit never saw (the evaluation scores
// only the others and leaves their truth unset).
void FromSequenceEvaluation(const SequenceEvaluation& s, const json& gt, Comparison& c) {
  const json truth = gt.is_object() ? gt.value("measurements_cm", json::object()) : json::object();
  for (const MeasurementError& m : s.measurements) {
    Comparison::Row row;
    if (m.available) {
      row.true_cm = m.true_cm;
      row.error_cm = m.error_cm;
    } else if (truth.contains(m.name) && truth[m.name].is_number()) {
      row.true_cm = truth[m.name].get<double>();
    }
    c.rows[m.name] = row;
  }
  if (s.frames > 0 && !s.joint_errors_cm.empty() &&
      s.joint_errors_cm.size() % static_cast<std::size_t>(s.frames) == 0) {
    const std::size_t joints = s.joint_errors_cm.size() / static_cast<std::size_t>(s.frames);
    for (int f = 0; f < s.frames; ++f) {
      double sum = 0;
      for (std::size_t j = 0; j < joints; ++j) sum += s.joint_errors_cm[f * joints + j];
      c.frame_joint_error_cm.push_back(sum / static_cast<double>(joints));
    }
  }
  c.joint_mean_cm = s.joints.mean_cm;
  c.joint_p95_cm = s.joints.p95_cm;
}

bool SameFile(const std::string& a, const fs::path& b) {
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

// The evaluation file's sequence that is this result, into `c`.
void FromEvaluationFile(const std::string& path, const fs::path& result_dir, Comparison& c) {
  const json eval = ReadJsonFile(path, "evaluation file");
  if (!eval.is_object() || eval.value("format", "") != "bodies-eval/1")
    ThrowInputError(path, "not a bodies-eval/1 file");
  if (!eval.contains("sequences") || !eval["sequences"].is_array() || eval["sequences"].empty())
    ThrowInputError(path, "has no sequences");
  const json& sequences = eval["sequences"];
  const json* chosen = sequences.size() == 1 ? &sequences[0] : nullptr;
  // A matching "result" path wins; a lone sequence is taken whatever path it names.
  for (const json& s : sequences) {
    if (!s.is_object()) ThrowInputError(path, "a sequence is not an object");
    const std::string result = s.value("result", "");
    if (SameFile(result, result_dir / "result.json") || SameFile(result, result_dir)) chosen = &s;
  }
  if (chosen == nullptr)
    ThrowInputError(path, "none of its " + std::to_string(sequences.size()) +
                              " sequences is the result " + result_dir.string());
  const json measurements = chosen->value("measurements_cm", json());
  if (measurements.is_object()) {
    for (const auto& [name, value] : measurements.items()) {
      Comparison::Row row;
      if (value.is_object()) {
        row.true_cm = NumberOr(value, "true");
        row.error_cm = NumberOr(value, "error");
        if (!std::isfinite(*row.true_cm) || !std::isfinite(*row.error_cm))
          ThrowInputError(path, "measurement '" + name + "' lacks its true or error value");
      }
      c.rows[name] = row;
    }
  }
  if (eval.contains("accuracy_cm") && eval["accuracy_cm"].is_object()) {
    for (const auto& [name, value] : eval["accuracy_cm"].items()) {
      if (value.is_object() && value.contains("verdict")) c.verdicts[name] = Text(value["verdict"]);
      c.sequences = std::max(c.sequences, value.is_object() ? value.value("sequences", 0) : 0);
    }
  }
  const json joints = chosen->value("joints_cm", json());
  if (std::isfinite(NumberOr(joints, "mean"))) c.joint_mean_cm = NumberOr(joints, "mean");
  if (std::isfinite(NumberOr(joints, "p95"))) c.joint_p95_cm = NumberOr(joints, "p95");
  c.source = "the evaluation " + path;
}

Comparison Compare(const fs::path& result_dir, const ReportOptions& options) {
  Comparison c;
  if (!options.sequence.empty() && fs::exists(fs::path(options.sequence) / "gt" / "gt.json")) {
    try {
      const std::string gt_file = (fs::path(options.sequence) / "gt" / "gt.json").string();
      FromSequenceEvaluation(EvaluateSequenceFolders(result_dir.string(), options.sequence),
                             ReadJsonFile(gt_file, "ground truth file"), c);
      c.source = "the ground truth of " + options.sequence;
    } catch (const InputError& e) {
      // The truth of another cut of the sequence, or of another model: say so, show the fit.
      c.note = std::string("no comparison with the ground truth: ") + e.what();
    }
  }
  if (!options.evaluation_file.empty()) {
    std::vector<double> frames = std::move(c.frame_joint_error_cm);
    c.rows.clear();
    FromEvaluationFile(options.evaluation_file, result_dir, c);
    c.frame_joint_error_cm = std::move(frames);
  }
  return c;
}

// The measurement names in the order of `bodies eval`, then any others of the result.
std::vector<std::string> MeasurementOrder(const json& measurements) {
  std::vector<std::string> names;
  for (const std::string& name : EvaluatedMeasurementNames())
    if (measurements.contains(name)) names.push_back(name);
  for (const auto& [name, value] : measurements.items())
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  return names;
}

// A table cell holding a number: the text rounded, data-value exact (JSON's shortest form).
std::string NumberCell(const char* column, const std::string& key, double value,
                       const char* format) {
  return Printf("<td class=\"num\" data-column=\"%s\" data-key=\"%s\" data-value=\"%s\">", column,
                EscapeMarkup(key).c_str(), json(value).dump().c_str()) +
         Printf(format, value) + "</td>";
}

std::string EmptyCell(const char* column, const std::string& key, const char* text) {
  return Printf("<td class=\"na\" data-column=\"%s\" data-key=\"%s\" data-value=\"null\">%s</td>",
                column, EscapeMarkup(key).c_str(), text);
}

std::string MeasurementTable(const json& result, const Comparison& c) {
  const json& measurements = result.value("measurements_cm", json::object());
  const json& unavailable = result.value("measurements_unavailable", json::object());
  const bool truth = !c.rows.empty();
  std::string html = "<table id=\"measurements\"><thead><tr><th>measure</th><th>fitted (cm)</th>";
  if (truth) {
    html +=
        "<th>truth (cm)</th><th>error (cm)</th><th>ISO 20685-1 limit (cm)</th>"
        "<th>|error| within limit</th>";
  }
  html += "<th>note</th></tr></thead><tbody>";
  const EvaluationOptions iso;
  for (const std::string& name : MeasurementOrder(measurements)) {
    const json& value = measurements[name];
    html += "<tr data-key=\"" + EscapeMarkup(name) + "\"><th>" + EscapeMarkup(name) + "</th>";
    std::string note;
    if (value.is_number()) {
      html += NumberCell("fitted", name, value.get<double>(), "%.1f");
    } else {
      html += EmptyCell("fitted", name, "n/a");
      note = unavailable.contains(name) ? Text(unavailable[name]) : "no value in result.json";
    }
    if (truth) {
      const auto row = c.rows.find(name);
      const std::optional<double> limit = IsoLimitCm(name, iso);
      if (row != c.rows.end() && row->second.true_cm && std::isfinite(*row->second.true_cm))
        html += NumberCell("truth", name, *row->second.true_cm, "%.1f");
      else
        html += EmptyCell("truth", name, "");
      if (row != c.rows.end() && row->second.error_cm)
        html += NumberCell("error", name, *row->second.error_cm, "%+.2f");
      else
        html += EmptyCell("error", name, "n/a");
      if (limit)
        html += NumberCell("limit", name, *limit, "&plusmn;%.1f");
      else
        html += EmptyCell("limit", name, "none");
      if (limit && row != c.rows.end() && row->second.error_cm) {
        const bool within = std::abs(*row->second.error_cm) <= *limit;
        html += Printf("<td class=\"%s\">%s</td>", within ? "good" : "bad", within ? "yes" : "no");
      } else {
        html += "<td></td>";
      }
      const auto verdict = c.verdicts.find(name);
      if (verdict != c.verdicts.end() && verdict->second != "no interval" &&
          verdict->second != "no limit") {
        note += (note.empty() ? "" : "; ") + std::string("ISO 20685-1 test over ") +
                std::to_string(c.sequences) + " sequences: " + verdict->second;
      }
    }
    html += "<td class=\"note\">" + EscapeMarkup(note) + "</td></tr>";
  }
  html += "</tbody></table>";
  if (truth) {
    html += "<p class=\"small\">Truth from " + EscapeMarkup(c.source) +
            ". The ISO 20685-1 limit bounds the mean error over many subjects (its test asks the "
            "95 % confidence interval of that mean to lie within the limit, `bodies eval` over "
            "several sequences); one subject's error within it is no verdict.</p>";
  }
  if (!c.note.empty()) html += "<p class=\"warning\">" + EscapeMarkup(c.note) + "</p>";
  return html;
}

std::string QualitySection(const json& result) {
  std::string html = "<section id=\"quality\"><h2>Quality</h2>";
  const json& quality = result.value("quality", json::object());
  const std::string verdict = quality.value("verdict", "unknown");
  html += "<p>Verdict: <strong id=\"verdict\" class=\"verdict-" + EscapeMarkup(verdict) + "\">" +
          EscapeMarkup(verdict) + "</strong></p>";
  if (quality.contains("reasons") && quality["reasons"].is_array() && !quality["reasons"].empty()) {
    html += "<ul id=\"quality-reasons\">";
    for (const json& reason : quality["reasons"])
      html += "<li>" + EscapeMarkup(Text(reason)) + "</li>";
    html += "</ul>";
  }
  html += "<table class=\"compact\"><tbody>";
  for (const char* key :
       {"frames", "frames_tracked", "frames_lost", "frames_unrecovered", "frames_rejected",
        "frames_border_cut", "overlap_median", "explained_median"}) {
    if (!quality.contains(key) || !quality[key].is_number()) continue;
    html += "<tr><th>" + EscapeMarkup(key) + "</th>" +
            NumberCell("quality", key, quality[key].get<double>(),
                       quality[key].is_number_integer() ? "%.0f" : "%.3f") +
            "</tr>";
  }
  html += "</tbody></table>";
  const json& warnings = result.value("warnings", json::array());
  html += "<h3>Warnings</h3>";
  if (warnings.is_array() && !warnings.empty()) {
    html += "<ul id=\"warnings\">";
    for (const json& warning : warnings) html += "<li>" + EscapeMarkup(Text(warning)) + "</li>";
    html += "</ul>";
  } else {
    html += "<p id=\"warnings\">none</p>";
  }
  return html + "</section>";
}

std::string PlotsSection(const json& result, const Comparison& c) {
  const json& frames = result.value("frames", json::array());
  LinePlot overlap{"plot-overlap", "overlap", "", {}, {}, {}, "frames not used for the shape"};
  LinePlot discrepancy{"plot-discrepancy",  "depth discrepancy", "mm", {}, {}, {},
                       overlap.marked_label};
  LinePlot energy{"plot-energy", "energy", "", {}, {}, {}, overlap.marked_label};
  LinePlot joints{"plot-joint-error",  "mean joint error against the truth", "cm", {}, {}, {},
                  overlap.marked_label};
  LinePlot ms{"plot-ms", "time per frame", "ms", {}, {}, {}, overlap.marked_label};
  bool any_ms = false;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const json& frame = frames[f];
    const double index = NumberOr(frame, "index");
    const bool marked = frame.contains("reason") && !frame["reason"].is_null();
    for (LinePlot* plot : {&overlap, &discrepancy, &energy, &joints, &ms}) {
      plot->x.push_back(std::isfinite(index) ? index : static_cast<double>(f));
      plot->marked.push_back(marked);
    }
    overlap.y.push_back(NumberOr(frame, "overlap"));
    discrepancy.y.push_back(kMillimetresPerMetre * NumberOr(frame, "discrepancy_m"));
    energy.y.push_back(NumberOr(frame, "energy"));
    joints.y.push_back(f < c.frame_joint_error_cm.size() ? c.frame_joint_error_cm[f] : NAN);
    ms.y.push_back(NumberOr(frame, "ms"));
    any_ms = any_ms || std::isfinite(ms.y.back());
  }
  std::string html = "<section id=\"plots\"><h2>Per frame</h2>";
  // Why the shaded frames were left out, with how many each reason covers.
  std::map<std::string, int> reasons;
  for (const json& frame : frames)
    if (frame.contains("reason") && !frame["reason"].is_null()) ++reasons[Text(frame["reason"])];
  if (!reasons.empty()) {
    html += "<p class=\"small\" id=\"frame-reasons\">Shaded: frames not used for the shape: ";
    bool first = true;
    for (const auto& [reason, count] : reasons) {
      html += (first ? "" : "; ") + std::to_string(count) + " &times; " + EscapeMarkup(reason);
      first = false;
    }
    html += ".</p>";
  }
  html += LinePlotSvg(overlap) + LinePlotSvg(discrepancy) + LinePlotSvg(energy);
  if (c.frame_joint_error_cm.size() == frames.size() && !frames.empty()) {
    html += LinePlotSvg(joints);
    if (c.joint_mean_cm && c.joint_p95_cm) {
      html += Printf(
          "<p class=\"small\">Joint error over all frames: mean %.2f cm, 95th "
          "percentile %.2f cm.</p>",
          *c.joint_mean_cm, *c.joint_p95_cm);
    }
  }
  if (any_ms) html += LinePlotSvg(ms);
  return html + "</section>";
}

std::string TimingsTable(const json& result) {
  const json& timings = result.value("timings_ms", json::object());
  std::string html =
      "<table class=\"compact\" id=\"timings\"><thead><tr><th>stage</th><th>ms per "
      "frame</th></tr></thead><tbody>";
  for (const auto& [stage, value] : timings.items()) {
    if (!value.is_number()) continue;
    html += "<tr><th>" + EscapeMarkup(stage) + "</th>" +
            NumberCell("timing", stage, value.get<double>(), "%.1f") + "</tr>";
  }
  html += "</tbody></table>";
  if (result.contains("fps") && result["fps"].is_number())
    html += Printf("<p>%.1f frames per second end to end.</p>", result["fps"].get<double>());
  return html;
}

// tags.svg without its XML prolog, to sit inside the page.
std::string InlineSvg(const std::string& svg) {
  const std::size_t start = svg.find("<svg");
  return start == std::string::npos ? std::string() : svg.substr(start);
}

std::string OverlaysSection(const fs::path& result_dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (fs::is_directory(result_dir / "overlays", ec)) {
    for (const fs::directory_entry& entry : fs::directory_iterator(result_dir / "overlays", ec))
      if (entry.path().extension() == ".png") files.push_back(entry.path());
  }
  if (files.empty()) return "";
  std::sort(files.begin(), files.end());
  std::string html =
      "<section id=\"overlays\"><h2>Contour overlays</h2><p class=\"small\">The depth contour "
      "and the fitted body's silhouette over the depth map (paper Fig. 10).</p><div "
      "class=\"gallery\">";
  for (const fs::path& file : files) {
    const std::string name = EscapeMarkup(file.stem().string());
    html += "<figure><img alt=\"" + name + "\" src=\"" + DataUri("image/png", ReadBytes(file)) +
            "\"><figcaption>" + name + "</figcaption></figure>";
  }
  return html + "</div></section>";
}

constexpr const char* kStyle = R"css(
body{font:14px/1.45 system-ui,sans-serif;margin:0 auto;max-width:1100px;padding:0 16px 40px;color:#222}
h1{font-size:22px;margin:18px 0 4px}h2{font-size:18px;margin:26px 0 8px}h3{font-size:15px}
table{border-collapse:collapse;margin:6px 0}th,td{padding:3px 10px;border-bottom:1px solid #ddd;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums}td.na{color:#888;text-align:right}
td.note{color:#555;font-size:13px}.good{color:#17773a}.bad{color:#b3261e}.small{font-size:12px;color:#555}
.warning{color:#8a5300}.verdict-good{color:#17773a}.verdict-poor{color:#8a5300}.verdict-failed{color:#b3261e}
#viewer{width:100%;height:520px;background:#eef0f3;border:1px solid #ccc}#viewer canvas{display:block}
.controls{display:flex;gap:10px;align-items:center;margin:6px 0}.controls input{flex:1}
.plot{display:block;margin:8px 0}.plot text{font-size:11px;fill:#444}.plot .plot-title{font-size:13px;fill:#222}
.plot-line{fill:none;stroke:#1f5fbf;stroke-width:1.4}circle.plot-line{fill:#1f5fbf}
.plot-grid{stroke:#e4e4e4}.plot-frame{fill:none;stroke:#999}.plot-marked{fill:#f6d5d2}
.gallery{display:flex;flex-wrap:wrap;gap:10px}.gallery img{max-width:320px;border:1px solid #ccc}
figure{margin:0}figcaption{font-size:12px;color:#555}.columns{display:flex;flex-wrap:wrap;gap:30px}
)css";

}  // namespace

std::string RenderReportPage(const std::string& result_dir_in, const ReportOptions& options) {
  const fs::path result_dir(result_dir_in);
  const std::string result_file = (result_dir / "result.json").string();
  const json result = ReadJsonFile(result_file, "result file");
  if (!result.is_object() || result.value("format", "") != "bodies-result/1")
    ThrowInputError(result_file, "not a bodies-result/1 file");
  const Comparison comparison = Compare(result_dir, options);

  std::string title = options.name;
  if (title.empty()) {
    const fs::path absolute = fs::absolute(result_dir).lexically_normal();
    title = (absolute.has_filename() ? absolute : absolute.parent_path()).filename().string();
  }
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">";
  html += "<title>bodies report: " + EscapeMarkup(title) + "</title><style>" + kStyle +
          "</style></head><body>";
  html += "<h1>bodies report: " + EscapeMarkup(title) + "</h1>";
  const json& frames = result.value("frames", json::array());
  html += Printf(
      "<p id=\"summary\">Model <code>%s</code>, basis <code>%s</code>, %s fit (%s), %zu "
      "frames, %d used for the shape.</p>",
      EscapeMarkup(Text(result.value("model", json("?")))).c_str(),
      EscapeMarkup(Text(result.value("basis", json("?")))).c_str(),
      EscapeMarkup(Text(result.value("mode", json("?")))).c_str(),
      EscapeMarkup(Text(result.value("reg", json("?")))).c_str(), frames.size(),
      result.value("frames_used_for_shape", 0));

  // --- the 3D view ---
  html += "<section id=\"body\"><h2>Fitted body</h2>";
  const fs::path glb = result_dir / "body.glb";
  std::error_code ec;
  if (fs::exists(glb, ec)) {
    std::vector<int> indices;
    for (const json& frame : frames) indices.push_back(frame.value("index", 0));
    html +=
        "<div id=\"viewer\"></div><div class=\"controls\"><button id=\"play\" "
        "disabled>Play</button><input type=\"range\" id=\"frame-slider\" min=\"0\" max=\"0\" "
        "value=\"0\" disabled aria-label=\"frame\"><span id=\"frame-label\"></span></div>";
    html +=
        "<p class=\"small\"><span id=\"viewer-status\">Loading the 3D view&hellip;</span> "
        "Drag to orbit, scroll to zoom, right-drag to pan. <a id=\"body-glb\" "
        "download=\"body.glb\" href=\"" +
        DataUri("model/gltf-binary", ReadBytes(glb)) + "\">Download body.glb</a></p>";
    html += "<script type=\"application/json\" id=\"frame-indices\">" + json(indices).dump() +
            "</script>";
  } else {
    html += "<p class=\"warning\">No body.glb in " + EscapeMarkup(result_dir.string()) + ".</p>";
  }
  html += "</section>";

  // --- measurements, tags ---
  html += "<section id=\"measurements-section\"><h2>Measurements</h2>" +
          MeasurementTable(result, comparison) + "</section>";
  const fs::path tags = result_dir / "tags.svg";
  if (fs::exists(tags, ec)) {
    html +=
        "<section id=\"tags\"><h2>Shape tags</h2><p class=\"small\">The active semantic "
        "blendshapes, sized by weight (paper Fig. 11).</p>" +
        InlineSvg(ReadBytes(tags)) + "</section>";
  }
  html += QualitySection(result);
  html += PlotsSection(result, comparison);
  html += OverlaysSection(result_dir);
  html += "<section id=\"speed\"><h2>Speed</h2>" + TimingsTable(result) + "</section>";
  html += "<p class=\"small\">Written by bodies from " + EscapeMarkup(title) + "/result.json.</p>";
  if (fs::exists(glb, ec)) html += "<script>" + std::string(ReportViewerScript()) + "</script>";
  html += "</body></html>\n";
  return html;
}

void WriteReportPage(const std::string& result_dir, const std::string& path,
                     const ReportOptions& options) {
  WriteFileAtomically(path, RenderReportPage(result_dir, options));
}

}  // namespace bodies
