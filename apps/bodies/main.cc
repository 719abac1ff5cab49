// bodies: the command line. Exit status 0 on success, 2 on bad input or usage, 1 on internal
// failure or an output that cannot be written (disk full); errors go to stderr in one line that
// names the file and the problem (DESIGN.md). A run stopped by SIGINT or SIGTERM
// (core/interrupt.h) exits 128 + the signal's number, after writing what `fit` or `simulate` did.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/error.h"
#include "core/interrupt.h"

namespace {

// One example per command, shown at the end of its --help (bodies_cli_test checks that every
// command has one). Paths as in the README: the shared data in ../shared.
struct Example {
  const char* command;  // the command's path below `bodies`, words separated by a space
  const char* line;
};
constexpr Example kExamples[] = {
    {"model", "bodies model info --model makehuman:../shared/makehuman --basis macro"},
    {"model info", "bodies model info --model makehuman:../shared/makehuman --basis macro"},
    {"model export", "bodies model export --shape height-max=0.5 --out tall.glb"},
    {"measure",
     "bodies measure --model makehuman:../shared/makehuman --basis macro+measure "
     "--shape weight-max=0.3 (or: bodies measure --mesh R/body_rest.obj --model SPEC)"},
    {"simulate", "bodies simulate --out SEQ --frames 120 --motion turn --seed 7"},
    {"fit", "bodies fit SEQ --out R --model makehuman:../shared/makehuman --basis macro+measure"},
    {"fit-scan", "bodies fit-scan SCAN/scan.ply --out R --model makehuman:../shared/makehuman"},
    {"demo", "bodies demo --out bodies-demo --frames 120"},
    {"eval", "bodies eval R1 SEQ1 R2 SEQ2 --out eval.json"},
    {"train-prior", "bodies train-prior --bvh ../shared/mocap/cmu --out prior.json"},
    {"import", "bodies import pcd ../shared/realdepth/pcl_five_people/five_people.pcd --out SEQ"},
    {"report", "bodies report R SEQ --out R/report.html"},
    {"capture", "bodies capture --out SEQ --frames 300"},
};

void AddExamples(CLI::App& command, const std::string& path) {
  for (const Example& example : kExamples) {
    if (path == example.command) command.footer(std::string("Example: ") + example.line);
  }
  for (CLI::App* sub : command.get_subcommands([](CLI::App*) { return true; })) {
    AddExamples(*sub, path.empty() ? sub->get_name() : path + " " + sub->get_name());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bodies: articulated motion and semantic body shape from depth sequences"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "bodies " BODIES_VERSION);
  // Global, before or after the command: `bodies --quiet fit ...` or `bodies fit ... --quiet`.
  app.add_flag_callback(
      "--quiet,-q", [] { bodies::app::SetQuiet(true); },
      "No progress and no informational lines on stderr (warnings and errors still)");
  app.fallthrough();
  bodies::app::AddModelCommands(app);
  bodies::app::AddMeasureCommand(app);
  bodies::app::AddSimulateCommand(app);
  bodies::app::AddFitCommand(app);
  bodies::app::AddFitScanCommand(app);
  bodies::app::AddDemoCommand(app);
  bodies::app::AddEvalCommand(app);
  bodies::app::AddTrainPriorCommand(app);
  bodies::app::AddImportCommand(app);
  bodies::app::AddReportCommand(app);
  bodies::app::AddCaptureCommand(app);
  AddExamples(app, "");
  // An unknown command, named (CLI11 would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string commands;
    for (const CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || command->get_name() == argv[1];
      commands += (commands.empty() ? "" : ", ") + command->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "bodies: unknown command '%s' (commands: %s)\n", argv[1],
                   commands.c_str());
      return 2;
    }
  }
  bodies::InstallInterruptHandlers();
  const auto interrupted_status = [] { return 128 + bodies::InterruptSignal(); };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // One line, as every other error (CLI11's own adds a second line).
    std::fprintf(stderr, "bodies: usage: %s (see bodies --help)\n", e.what());
    return 2;
  } catch (const bodies::InputError& e) {
    if (bodies::InterruptRequested()) {
      std::fprintf(stderr, "bodies: interrupted by %s: %s\n", bodies::InterruptSignalName(),
                   e.what());
      return interrupted_status();
    }
    std::fprintf(stderr, "bodies: %s\n", e.what());
    return 2;
  } catch (const bodies::OutputError& e) {
    // The writers are atomic (core/atomic_file.h): the staged output is gone with the error.
    std::fprintf(stderr, "bodies: %s; nothing written\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bodies: internal error: %s\n", e.what());
    return 1;
  }
  return bodies::InterruptRequested() ? interrupted_status() : 0;
}
