// bodies capture --out SEQ [--frames N] [--device kinect|openni2|FILE.oni]
//
// Records a depth camera into a bodies-seq/1 sequence (capture/capture_session.h), with the
// camera's intrinsics and depth scale in sequence.json. The sequence is staged and appears at
// SEQ whole at the end; SIGINT or SIGTERM (core/interrupt.h) ends the capture after the frame at
// hand and keeps the frames so far. No camera: one line naming it, exit 2, nothing written.

#include <cstdio>
#include <memory>
#include <string>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "capture/capture_session.h"
#include "capture/depth_source.h"
#include "core/error.h"
#include "core/interrupt.h"

namespace bodies::app {

void AddCaptureCommand(CLI::App& app) {
  struct Args {
    std::string out;
    int frames = 0;
    std::string device = "kinect";
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("capture", "Record a depth camera into a sequence");
  cmd->add_option("--out", args->out, "Sequence folder to write (bodies-seq/1)")->required();
  cmd->add_option("--frames", args->frames, "Stop after N frames (0: at Ctrl-C or the end)")
      ->capture_default_str();
  cmd->add_option("--device", args->device,
                  "kinect (libfreenect; FAKENECT_PATH plays a dump), openni2 or FILE.oni")
      ->capture_default_str();
  cmd->callback([args] {
    if (args->frames < 0) ThrowInputError("--frames", "must be >= 0");
    const std::unique_ptr<DepthSource> camera = OpenDepthSource(args->device);
    ProgressBar bar("capture", args->frames);
    CaptureOptions options;
    options.max_frames = args->frames;
    options.stop_requested = [] { return InterruptRequested(); };
    options.on_frame = [&](int frames) {
      bar.Update(frames);
      RaiseTestInterrupt(frames);
    };
    const CaptureSummary summary = RecordSequence(*camera, args->out, options);
    bar.Finish();
    if (summary.stopped) {
      std::fprintf(stderr, "bodies: %s: capture ended by %s after %d frames, all kept\n",
                   args->out.c_str(), InterruptSignalName(), summary.frames);
    }
    std::printf("wrote %s: %d frames from %s\n", args->out.c_str(), summary.frames,
                camera->name().c_str());
  });
}

}  // namespace bodies::app
