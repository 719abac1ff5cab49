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
void AddFitScanCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddTrainPriorCommand(CLI::App& app);
void AddImportCommand(CLI::App& app);
void AddReportCommand(CLI::App& app);
void AddCaptureCommand(CLI::App& app);

// Options shared by commands that take a body model.
struct ModelOptions {
  std::string spec = "default";
  std::string basis;
  std::vector<std::string> shape;  // NAME=VALUE
};
void AddModelOptions(CLI::App& command, ModelOptions& options, bool with_shape);

// Everything `bodies fit` does, for the fit and demo commands (cmd_fit.cc).
struct FitRequest {
  std::string sequence;
  std::string out;
  std::string model_spec;  // empty: the sequence's gt.json "model", else "default"
  std::string basis;
  std::string reg = "l1";
  std::string mode = "online";
  bool track_only = false;
  // gt, mean, or a previous result (folder or result.json); empty: gt when SEQ has gt/gt.json.
  std::string shape_from;
  bool use_landmarks = true;
  int frames = 0;
  int overlays = 0;
  std::string config;
  std::string prior;
  int threads = 0;  // recorded in result.json (the caller sets the ThreadLimit)
  bool progress = true;
  // --live: track a camera (capture/depth_source.h's OpenDepthSource name) instead of
  // `sequence`, recording its frames into `record` when set.
  bool live = false;
  std::string device = "kinect";
  std::string record;
};
struct FitReport {
  int frames = 0;  // tracked (those done when interrupted)
  bool interrupted = false;
  int frames_used = 0;
  double fps = 0;
  double tracking_ms = 0;  // per frame
  double modeling_ms = 0;  // per frame
};
FitReport RunFit(const FitRequest& request);

}  // namespace bodies::app
