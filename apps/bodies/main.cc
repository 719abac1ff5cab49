// bodies: the command line. Exit status 0 on success, 2 on bad input or usage, 1 on internal
// failure; errors go to stderr in one line that names the file and the problem (DESIGN.md).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/bodies/commands.h"
#include "core/error.h"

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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const bodies::InputError& e) {
    std::fprintf(stderr, "bodies: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bodies: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
