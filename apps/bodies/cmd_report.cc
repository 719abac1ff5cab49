// bodies report RESULT_DIR [SEQ_DIR] [--eval EVAL.json] [--out FILE]
//
// Writes report.html (report/report_page.h) for an existing fit result: RESULT_DIR/report.html
// unless --out names another file. With SEQ_DIR (a simulated sequence with gt/gt.json) the page
// compares the fit with the truth as `bodies eval RESULT_DIR SEQ_DIR` does; with --eval it takes
// the truth, errors and ISO 20685-1 verdicts from that `bodies eval` report.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/bodies/commands.h"
#include "report/report_page.h"

namespace bodies::app {

void AddReportCommand(CLI::App& app) {
  struct Args {
    std::string result;
    std::string out;
    ReportOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("report", "Write report.html, the page a person opens, for a fit result");
  cmd->add_option("result", args->result, "A fit's output folder (with result.json)")->required();
  cmd->add_option("sequence", args->options.sequence,
                  "The sequence it was fitted to: with gt/gt.json, the page shows the truth");
  cmd->add_option("--eval", args->options.evaluation_file,
                  "A `bodies eval` report (JSON) to take truth, errors and ISO verdicts from");
  cmd->add_option("--out", args->out, "The page to write (default RESULT/report.html)");
  cmd->callback([args] {
    const std::string out = args->out.empty()
                                ? (std::filesystem::path(args->result) / "report.html").string()
                                : args->out;
    WriteReportPage(args->result, out, args->options);
    std::printf("wrote %s (%ju bytes)\n", out.c_str(),
                static_cast<std::uintmax_t>(std::filesystem::file_size(out)));
  });
}

}  // namespace bodies::app
