// The conventions every command shares (issue 22 item 6): `--version`, the global `--quiet`, a
// progress bar on a terminal only, nothing but results on stdout when piped, and an example at
// the end of every command's --help.

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "apps/bodies/cli_test_support.h"
#include "testing/run_program.h"

namespace bodies::testing {
namespace {

// A small simulate run: the default model, 4 frames, no RGB (a second or two).
std::string SimulateArgs(const UniqueFolder& folder) {
  return "simulate --frames 4 --no-rgb --out " + (folder / "seq").string();
}

// `command` on a pseudo-terminal (util-linux script), stdout to `stdout_file`: what the returned
// run's `out` holds is what the program wrote to its terminal stderr.
ProgramRun RunOnTerminal(const std::string& command, const std::string& stdout_file) {
  return RunProgram("script -qec '" + command + " >" + stdout_file + "' /dev/null");
}

TEST(Conventions, VersionPrintsTheProjectVersion) {
  const ProgramRun run = RunBodies("--version");
  EXPECT_EQ(run.status, 0);
  EXPECT_EQ(run.out, "bodies " BODIES_VERSION "\n");
  EXPECT_EQ(run.err, "");
}

TEST(Conventions, PipedSimulatePrintsOnlyItsResult) {
  const UniqueFolder folder;
  const ProgramRun run = RunBodies(SimulateArgs(folder));
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.out, "wrote " + (folder / "seq").string() + " (4 frames)\n");
  EXPECT_EQ(run.err, "") << "stderr is not a terminal: no progress bar";
}

TEST(Conventions, ProgressOnATerminalUnlessQuiet) {
  const UniqueFolder folder;
  const std::string out_file = (folder / "stdout.txt").string();
  const ProgramRun loud =
      RunOnTerminal(std::string(BODIES_EXE " ") + SimulateArgs(folder), out_file);
  ASSERT_EQ(loud.status, 0) << loud.out;
  EXPECT_NE(loud.out.find("simulate ["), std::string::npos) << loud.out;
  EXPECT_NE(loud.out.find("4/4"), std::string::npos) << loud.out;
  EXPECT_EQ(ReadText(out_file), "wrote " + (folder / "seq").string() + " (4 frames)\n");

  // --quiet before or after the command.
  for (const std::string& args :
       {"--quiet " + SimulateArgs(folder), SimulateArgs(folder) + " -q"}) {
    const ProgramRun quiet = RunOnTerminal(std::string(BODIES_EXE " ") + args, out_file);
    ASSERT_EQ(quiet.status, 0) << quiet.out;
    EXPECT_EQ(quiet.out, "") << args;
    EXPECT_EQ(ReadText(out_file), "wrote " + (folder / "seq").string() + " (4 frames)\n");
  }
}

TEST(Conventions, QuietKeepsErrors) {
  const ProgramRun run = RunBodies("--quiet simulate --frames 0 --out /nonexistent/x");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("bodies: "), std::string::npos) << run.err;
}

// The names listed under "Subcommands:" in a --help text.
std::vector<std::string> SubcommandsIn(const std::string& help) {
  std::vector<std::string> names;
  const std::size_t section = help.find("\nSubcommands:\n");
  if (section == std::string::npos) return names;
  std::istringstream lines(help.substr(section + 14));
  std::string line;
  while (std::getline(lines, line) && line.rfind("  ", 0) == 0) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    names.push_back(name);
  }
  return names;
}

TEST(Conventions, EveryCommandsHelpEndsWithAnExample) {
  const ProgramRun top = RunBodies("--help");
  EXPECT_NE(top.out.find("--version"), std::string::npos);
  EXPECT_NE(top.out.find("--quiet"), std::string::npos);
  // Every command and subcommand the help lists, found by walking the help texts.
  std::vector<std::string> commands = SubcommandsIn(top.out);
  EXPECT_GE(commands.size(), 9u) << top.out;
  int checked = 0;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    const std::string command = commands[i];
    const ProgramRun run = RunBodies(command + " --help");
    EXPECT_EQ(run.status, 0) << command;
    EXPECT_NE(run.out.find("\nExample: bodies " + command + " "), std::string::npos)
        << command << ":\n"
        << run.out;
    for (const std::string& sub : SubcommandsIn(run.out)) commands.push_back(command + " " + sub);
    ++checked;
  }
  EXPECT_GE(checked, 11) << "model info and model export too";
}

}  // namespace
}  // namespace bodies::testing
