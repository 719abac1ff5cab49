#pragma once

// Each command of the bodies program registers itself on the CLI11 app. Commands parse options
// and call the libraries; they hold no algorithm.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace bodies::app {

void AddModelCommands(CLI::App& app);
void AddMeasureCommand(CLI::App& app);
void AddSimulateCommand(CLI::App& app);
void AddFitCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddTrainPriorCommand(CLI::App& app);

// Options shared by commands that take a body model.
struct ModelOptions {
  std::string spec = "default";
  std::string basis;
  std::vector<std::string> shape;  // NAME=VALUE
};
void AddModelOptions(CLI::App& command, ModelOptions& options, bool with_shape);

}  // namespace bodies::app
