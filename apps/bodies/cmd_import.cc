// bodies import FORMAT SRC --out SEQ [--intrinsics fx,fy,cx,cy] [--depth-scale S] [--fps F]
//                [--rgb DIR] [--skeleton FILE --skeleton-format nite15|kinect2|msr20]
//
// Turns another tool's recording (FORMAT tum, png, raw or pcd) into a bodies-seq/1 folder
// (io/importers.h), written whole or not at all, and prints what it found: frames, intrinsics
// (given, estimated or default), depth scale, and a skeleton's detected mirroring and sides.

#include <cstdio>
#include <memory>
#include <optional>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/error.h"
#include "io/importers.h"

namespace bodies::app {

void AddImportCommand(CLI::App& app) {
  struct Args {
    std::string format;
    std::string source;
    std::string out;
    std::string intrinsics;
    std::optional<double> depth_scale;
    std::optional<double> fps;
    std::string rgb;
    std::string skeleton;
    std::string skeleton_format;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "import", "Convert a recording (tum, png, raw or pcd) into a bodies-seq/1 sequence");
  cmd->add_option("format", args->format, "tum, png, raw or pcd")->required();
  cmd->add_option("source", args->source, "Source folder (raw and pcd: also one file)")->required();
  cmd->add_option("--out", args->out, "Sequence folder to write")->required();
  cmd->add_option("--intrinsics", args->intrinsics, "fx,fy,cx,cy in pixels");
  cmd->add_option("--depth-scale", args->depth_scale, "Metres per depth unit");
  cmd->add_option("--fps", args->fps, "Frame rate (default: from timestamps, else 30)");
  cmd->add_option("--rgb", args->rgb, "png: folder of colour frames paired in sorted order");
  cmd->add_option("--skeleton", args->skeleton, "Skeleton file to import as landmarks");
  cmd->add_option("--skeleton-format", args->skeleton_format, "nite15, kinect2 or msr20");
  cmd->callback([args] {
    ImportOptions options;
    options.format = ParseImportFormat(args->format, "FORMAT");
    options.source = args->source;
    options.rgb_folder = args->rgb;
    if (!args->intrinsics.empty())
      options.intrinsics = ParseIntrinsics(args->intrinsics, "--intrinsics");
    options.depth_scale = args->depth_scale;
    options.fps = args->fps;
    if (args->skeleton.empty() != args->skeleton_format.empty())
      ThrowInputError("--skeleton", "goes with --skeleton-format (nite15, kinect2 or msr20)");
    if (!args->skeleton.empty()) {
      options.skeleton = args->skeleton;
      options.skeleton_format = ParseSkeletonFormat(args->skeleton_format, "--skeleton-format");
    }
    ProgressBar bar("import", 1);
    const ImportSummary summary =
        ImportSequence(options, args->out, [&](int done, int frames) { bar.Update(done, frames); });
    bar.Finish();

    for (const std::string& warning : summary.warnings)
      std::fprintf(stderr, "bodies import: warning: %s\n", warning.c_str());
    const SequenceInfo& info = summary.info;
    std::printf("imported %d frames (%dx%d, %.3g fps, %s) into %s\n", info.frames,
                info.camera.width, info.camera.height, info.fps,
                info.has_rgb() ? "depth + rgb" : "depth only", args->out.c_str());
    if (summary.dropped_frames > 0) {
      std::printf("dropped %d of %d depth frames without an rgb frame within %.3g s\n",
                  summary.dropped_frames, summary.source_frames, options.max_rgb_offset_s);
    }
    std::printf("intrinsics (%s): fx %.2f fy %.2f cx %.2f cy %.2f\n",
                summary.intrinsics_from.c_str(), info.camera.fx, info.camera.fy, info.camera.cx,
                info.camera.cy);
    if (summary.estimated) {
      std::printf("  fitted to %d points, rms %.3f px\n", summary.estimated->points,
                  summary.estimated->rms_px);
    }
    std::printf("depth scale: %.6g m per unit\n", info.depth_scale);
    if (summary.convention) {
      const SkeletonConvention& c = *summary.convention;
      std::printf(
          "skeleton: %d frames; x %s (joints on depth: %.0f %% unmirrored, %.0f %% "
          "mirrored); sides %s (facing the camera in %d frames, away in %d)\n",
          summary.skeleton_frames, c.mirror_x ? "mirrored" : "not mirrored",
          100 * c.on_depth_unmirrored, 100 * c.on_depth_mirrored,
          c.swap_sides ? "swapped" : "as labelled", c.frames_facing_camera, c.frames_facing_away);
    }
  });
}

}  // namespace bodies::app
