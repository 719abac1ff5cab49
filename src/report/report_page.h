#pragma once

// report.html (DESIGN.md "What a user gets"): the one page a person opens for a fit. It is a
// single self-contained file, readable from disk with no network: the fitted body in a 3D view
// (body.glb as a base64 data: URI, shown by the three.js viewer of report/viewer_script.h, with
// its texture and the tracked motion on a frame slider), the measurement table (truth, error and
// the ISO 20685-1 limit when there is ground truth or an evaluation; "n/a" and the reason where a
// site was never seen), the tag cloud (tags.svg inline), the quality verdict and the warnings,
// per-frame plots as inline SVG (overlap, depth discrepancy, energy, joint error with ground
// truth, milliseconds when result.json has frames[].ms) and the contour overlays as data: URIs.
//
// Everything but the viewer is static HTML, so the numbers read the same with scripts or WebGL
// off; table cells carry the exact result.json value in data-value (the text shows it rounded to
// 0.1 cm).

#include <string>

namespace bodies {

struct ReportOptions {
  // The sequence folder the result was fitted to. When it holds gt/gt.json, the page compares
  // the fit with the truth as `bodies eval RESULT SEQ` does (pipeline/evaluation.h): the
  // measurements' truth and error and the per-frame joint error. Empty: no comparison.
  std::string sequence;
  // A `bodies eval` report (bodies-eval/1) to take the measurements' truth, errors and ISO
  // 20685-1 verdicts from instead: its sequence whose "result" is this result, or its only one.
  // Empty: none.
  std::string evaluation_file;
  // What the page calls the result (its title); empty: result_dir's folder name. `fit` writes
  // the page in a staging folder and names it by its final folder.
  std::string name;
};

// The page for the fit output folder `result_dir` (result.json; body.glb, tags.svg and
// overlays/*.png where present). InputError naming the file when result.json is missing or not a
// bodies-result/1, the evaluation file is malformed or names none of its sequences as this
// result. A sequence whose ground truth does not match the result (other frames, another model)
// is noted on the page, not an error.
std::string RenderReportPage(const std::string& result_dir, const ReportOptions& options = {});

// Writes RenderReportPage(result_dir, options) to `path` atomically.
void WriteReportPage(const std::string& result_dir, const std::string& path,
                     const ReportOptions& options = {});

}  // namespace bodies
