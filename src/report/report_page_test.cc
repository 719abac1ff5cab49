#include "report/report_page.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "report/base64.h"
#include "report/viewer_script.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::TempFolder;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A result folder as `bodies fit` writes it, reduced to what the page reads; chest was never
// seen (null, with its reason).
json SmallResult() {
  json frames = json::array();
  for (int f = 0; f < 4; ++f) {
    frames.push_back({{"index", 10 + f},
                      {"overlap", 0.8 + 0.01 * f},
                      {"discrepancy_m", 0.01},
                      {"energy", 5.0 - f},
                      {"reason", f == 2 ? json("lost") : json(nullptr)}});
  }
  return {{"format", "bodies-result/1"},
          {"model", "default"},
          {"basis", "macro"},
          {"reg", "l1"},
          {"mode", "online"},
          {"measurements_cm",
           {{"height", 171.23456789}, {"waist", 80.04}, {"chest", nullptr}, {"hips", 99.96}}},
          {"measurements_unavailable", {{"chest", "the chest was never in view"}}},
          {"frames", frames},
          {"frames_used_for_shape", 3},
          {"warnings", {"a <warning> & more"}},
          {"quality", {{"verdict", "poor"}, {"reasons", {"few frames"}}, {"frames", 4}}},
          {"timings_ms", {{"total", 40.0}}},
          {"fps", 25.0}};
}

void WriteResultFolder(const fs::path& dir, const json& result) {
  fs::create_directories(dir / "overlays");
  WriteText(dir / "result.json", result.dump(1));
  WriteText(dir / "body.glb", "glTF-not-really");
  WriteText(dir / "tags.svg",
            "<?xml version=\"1.0\"?>\n<svg id=\"tag-cloud\"><text>tall</text></svg>");
  WriteText(dir / "overlays" / "frame_000010.png", "PNG-bytes");
}

TEST(ReportPage, HoldsEveryPartInlineWithExactValues) {
  TempFolder folder;
  const fs::path dir = folder.path() / "result";
  WriteResultFolder(dir, SmallResult());
  const std::string html = RenderReportPage(dir.string());

  // Fitted values: exact in data-value, rounded in the text; chest n/a with its reason.
  EXPECT_NE(html.find("data-column=\"fitted\" data-key=\"height\" data-value=\"171.23456789\">"
                      "171.2</td>"),
            std::string::npos);
  EXPECT_NE(html.find("data-column=\"fitted\" data-key=\"chest\" data-value=\"null\">n/a</td>"),
            std::string::npos);
  EXPECT_NE(html.find("the chest was never in view"), std::string::npos);
  // No truth given: no truth column.
  EXPECT_EQ(html.find("data-column=\"truth\""), std::string::npos);
  // Warnings escaped, verdict shown.
  EXPECT_NE(html.find("a &lt;warning&gt; &amp; more"), std::string::npos);
  EXPECT_NE(html.find("id=\"verdict\" class=\"verdict-poor\">poor<"), std::string::npos);
  // Files inline: the glb and the overlay as data URIs, the tag cloud without its prolog.
  EXPECT_NE(html.find("href=\"" + DataUri("model/gltf-binary", "glTF-not-really") + "\""),
            std::string::npos);
  EXPECT_NE(html.find("src=\"" + DataUri("image/png", "PNG-bytes") + "\""), std::string::npos);
  EXPECT_NE(html.find("<svg id=\"tag-cloud\">"), std::string::npos);
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  // Plots of the per-frame values; no joint error or ms without them.
  EXPECT_NE(html.find("data-series=\"plot-overlap\""), std::string::npos);
  EXPECT_NE(html.find("data-series=\"plot-discrepancy\""), std::string::npos);
  EXPECT_EQ(html.find("data-series=\"plot-joint-error\""), std::string::npos);
  EXPECT_EQ(html.find("data-series=\"plot-ms\""), std::string::npos);
  EXPECT_NE(html.find("[10,11,12,13]"), std::string::npos);
  // The viewer script, and nothing loaded from elsewhere.
  EXPECT_NE(html.find(std::string(ReportViewerScript())), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
}

TEST(ReportPage, PlotsMillisecondsWhenFramesHaveThem) {
  TempFolder folder;
  json result = SmallResult();
  for (json& frame : result["frames"]) frame["ms"] = 33.0;
  WriteResultFolder(folder.path(), result);
  EXPECT_NE(RenderReportPage(folder.path().string()).find("data-series=\"plot-ms\""),
            std::string::npos);
}

TEST(ReportPage, TakesTruthErrorsAndVerdictsFromAnEvaluation) {
  TempFolder folder;
  const fs::path dir = folder.path() / "result";
  WriteResultFolder(dir, SmallResult());
  const json eval = {
      {"format", "bodies-eval/1"},
      {"sequences",
       {{{"result", (dir / "result.json").string()},
         {"measurements_cm",
          {{"height", {{"fitted", 171.23456789}, {"true", 170.0}, {"error", 1.23456789}}},
           {"waist", {{"fitted", 80.04}, {"true", 80.5}, {"error", -0.46}}},
           {"hips", {{"fitted", 99.96}, {"true", 97.0}, {"error", 2.96}}},
           {"chest", nullptr}}},
         {"joints_cm", {{"mean", 2.5}, {"p95", 5.0}}}}}},
      {"accuracy_cm", {{"waist", {{"sequences", 1}, {"verdict", "no interval"}}}}}};
  WriteText(folder.path() / "eval.json", eval.dump());
  ReportOptions options;
  options.evaluation_file = (folder.path() / "eval.json").string();
  const std::string html = RenderReportPage(dir.string(), options);
  EXPECT_NE(html.find("data-column=\"truth\" data-key=\"height\" data-value=\"170.0\">170.0</td>"),
            std::string::npos);
  EXPECT_NE(html.find("data-column=\"error\" data-key=\"waist\" data-value=\"-0.46\">-0.46</td>"),
            std::string::npos);
  // ISO 20685-1: 9 mm for large girths; hips' 2.96 cm is outside, waist's 0.46 cm within.
  EXPECT_NE(html.find("data-column=\"limit\" data-key=\"hips\" data-value=\"0.9\">&plusmn;0.9"),
            std::string::npos);
  EXPECT_NE(html.find("data-key=\"hips\" data-value=\"2.96\">+2.96</td><td "
                      "class=\"num\" data-column=\"limit\" data-key=\"hips\" data-value=\"0.9\">"
                      "&plusmn;0.9</td><td class=\"bad\">no</td>"),
            std::string::npos);
  EXPECT_NE(html.find("data-column=\"limit\" data-key=\"height\" data-value=\"null\">none</td>"),
            std::string::npos);
  EXPECT_NE(html.find("data-column=\"error\" data-key=\"chest\" data-value=\"null\">n/a</td>"),
            std::string::npos);
}

TEST(ReportPage, ComparesWithTheSequencesGroundTruthFrameByFrame) {
  TempFolder folder;
  const fs::path dir = folder.path() / "result";
  json result = SmallResult();
  result["measurements_cm"]["thigh"] = 55.0;
  result["measurements_cm"]["upper_arm"] = 30.0;
  json gt_frames = json::array();
  for (json& frame : result["frames"]) {
    const double x = 0.01 * frame["index"].get<double>();
    frame["joints_camera"] = {{"head", {x, 0.0, 2.0}}, {"neck", {x, 0.2, 2.0}}};
    // 1 cm off on the head, 3 cm on the neck: a mean of 2 cm every frame.
    gt_frames.push_back({{"index", frame["index"]},
                         {"joints_camera", {{"head", {x, 0.01, 2.0}}, {"neck", {x, 0.23, 2.0}}}}});
  }
  WriteResultFolder(dir, result);
  const json gt = {{"model", "default"},
                   {"subject", {{"seed", 1}}},
                   {"frames", gt_frames},
                   {"measurements_cm",
                    {{"height", 170.0},
                     {"chest", 92.5},
                     {"waist", 80.5},
                     {"hips", 97.0},
                     {"thigh", 54.0},
                     {"upper_arm", 30.5}}}};
  fs::create_directories(folder.path() / "sequence" / "gt");
  WriteText(folder.path() / "sequence" / "gt" / "gt.json", gt.dump());
  ReportOptions options;
  options.sequence = (folder.path() / "sequence").string();
  const std::string html = RenderReportPage(dir.string(), options);
  EXPECT_NE(html.find("data-column=\"error\" data-key=\"thigh\" data-value=\"1.0\">+1.00</td>"),
            std::string::npos);
  // Chest was never seen: no error, but its truth is still shown.
  EXPECT_NE(html.find("data-column=\"truth\" data-key=\"chest\" data-value=\"92.5\">92.5</td>"),
            std::string::npos);
  EXPECT_NE(html.find("data-column=\"error\" data-key=\"chest\" data-value=\"null\">n/a</td>"),
            std::string::npos);
  EXPECT_NE(html.find("data-series=\"plot-joint-error\""), std::string::npos);
  EXPECT_NE(html.find("mean 2.00 cm"), std::string::npos);

  // Ground truth of other frames: the page says so and shows the fit alone.
  gt_frames[0]["index"] = 99;
  WriteText(folder.path() / "sequence" / "gt" / "gt.json",
            json({{"model", "default"},
                  {"subject", nullptr},
                  {"frames", gt_frames},
                  {"measurements_cm", gt["measurements_cm"]}})
                .dump());
  const std::string unmatched = RenderReportPage(dir.string(), options);
  EXPECT_NE(unmatched.find("no comparison with the ground truth"), std::string::npos);
  EXPECT_EQ(unmatched.find("data-column=\"truth\""), std::string::npos);
}

TEST(ReportPage, BadInputThrowsInputErrorNamingTheFile) {
  TempFolder folder;
  EXPECT_THROW(RenderReportPage(folder.path().string()), InputError);
  WriteText(folder.path() / "result.json", "{\"format\": \"something-else\"}");
  try {
    RenderReportPage(folder.path().string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("result.json"), std::string::npos) << e.what();
  }
  WriteResultFolder(folder.path(), SmallResult());
  const json eval = {{"format", "bodies-eval/1"},
                     {"sequences", {{{"result", "/elsewhere/a"}}, {{"result", "/elsewhere/b"}}}}};
  WriteText(folder.path() / "eval.json", eval.dump());
  ReportOptions options;
  options.evaluation_file = (folder.path() / "eval.json").string();
  EXPECT_THROW(RenderReportPage(folder.path().string(), options), InputError);
}

TEST(ReportPage, ViewerScriptIsSafeToInline) {
  const std::string_view script = ReportViewerScript();
  EXPECT_GT(script.size(), 100000u);  // three.js is in it
  EXPECT_EQ(script.find("</script"), std::string_view::npos);
  EXPECT_EQ(script.find("<!--"), std::string_view::npos);
  EXPECT_NE(script.find("bodiesViewer"), std::string_view::npos);
}

}  // namespace
}  // namespace bodies
