// bodies: the command line. Exit status 0 on success, 2 on bad input or usage, 1 on internal
// failure or an output that cannot be written (disk full); errors go to stderr in one line that
// names the file and the problem (DESIGN.md). A run stopped by SIGINT or SIGTERM
// (core/interrupt.h) exits 128 + the signal's number, after writing what `fit` or `simulate` did.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "apps/bodies/commands.h"
#include "core/error.h"
#include "core/interrupt.h"

int main(int argc, char** argv) {
  CLI::App app{"bodies: articulated motion and semantic body shape from depth sequences"};
  app.require_subcommand(1);
  bodies::app::AddModelCommands(app);
  bodies::app::AddMeasureCommand(app);
  bodies::app::AddSimulateCommand(app);
  bodies::app::AddFitCommand(app);
  bodies::app::AddDemoCommand(app);
  bodies::app::AddEvalCommand(app);
  bodies::app::AddTrainPriorCommand(app);
  bodies::app::AddImportCommand(app);
  bodies::app::AddReportCommand(app);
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
