// bodies simulate --out DIR [--model SPEC] [--subject random|mean] [--seed N] [--frames N]
//                 [--motion turn|walk|arms|tpose|apose|psi|bvh:FILE] [--noise kinect1|none]
//                 [--no-rgb] [--no-landmarks] [--displacement N] [--subject-seed N]
//                 [--wall-distance M] [--furniture N] [--second-person] [--remove-background]
//                 [--leave-view FRAME] [--crossing FRAME]
//                 [--framing full|upper] [--clothing none|loose]
//                 [--scan [--views N]]   a fused turntable scan instead (sim/fused_scan.h)
//
// SIGINT or SIGTERM (core/interrupt.h) ends the sequence after the frame at hand: DIR is a valid
// bodies-seq/1 of the frames written (gt/gt.json: "interrupted": true).

#include <cstdio>
#include <memory>
#include <numbers>

#include "apps/bodies/commands.h"
#include "apps/bodies/progress_bar.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "model/model_spec.h"
#include "sim/fused_scan.h"
#include "sim/simulator.h"

namespace bodies::app {

void AddSimulateCommand(CLI::App& app) {
  struct Args {
    ModelOptions model;
    std::string out;
    std::string noise = "kinect1";
    bool no_rgb = false;
    bool no_landmarks = false;
    double start_yaw_deg = 0;
    SimulatorOptions sim;
    bool scan = false;
    FusedScanOptions fused;
    double max_incidence_deg = -1;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "Write a synthetic Kinect-like sequence with ground truth");
  AddModelOptions(*cmd, args->model, /*with_shape=*/false);
  cmd->add_option("--out", args->out, "Output folder (bodies-seq/1)")->required();
  cmd->add_option("--subject", args->sim.subject.kind, "random (seeded) or mean")
      ->capture_default_str();
  cmd->add_option("--seed", args->sim.seed, "Seed of every random choice")->capture_default_str();
  cmd->add_option("--subject-seed", args->sim.subject_seed,
                  "Seed of the subject alone (0 = from --seed): same person, other sequence")
      ->capture_default_str();
  cmd->add_option("--frames", args->sim.frames, "Number of frames")->capture_default_str();
  cmd->add_option("--motion", args->sim.motion,
                  "turn, walk, arms, bvh:FILE, or a scanning pose held while turning in place: "
                  "tpose (arms horizontal), apose (arms 45 deg down), psi (upper arms up, "
                  "forearms vertical)")
      ->capture_default_str();
  cmd->add_option("--start-yaw", args->start_yaw_deg,
                  "The subject's facing at the first frame of a turn or scanning pose, degrees "
                  "(0 faces the camera, 180 faces away)")
      ->capture_default_str();
  cmd->add_option("--noise", args->noise, "kinect1 or none")->capture_default_str();
  cmd->add_option("--displacement", args->sim.subject.bumps,
                  "Number of smooth non-blendshape bumps added to the subject (0 = none)")
      ->capture_default_str();
  cmd->add_option("--wall-distance", args->sim.wall_clearance_m,
                  "Metres between the wall behind the subject and the farthest their body "
                  "reaches towards it over the motion (real recordings: 0.2-0.5; default: the "
                  "room's wall, 1.5 m behind their axis)");
  cmd->add_option("--furniture", args->sim.scene.furniture_count,
                  "Pieces of furniture beside the subject, 0.3-1.0 m to the side (chairs, "
                  "then tables or boxes)")
      ->capture_default_str();
  cmd->add_flag("--second-person", args->sim.second_person,
                "Another (seeded) person walking in place 1-2 m behind and to the side; gt and "
                "landmarks stay the subject's");
  cmd->add_option(
      "--leave-view", args->sim.leave_at_frame,
      "From this frame the subject walks sideways out of view (--walk-speed), stays out "
      "1 s and walks back (gt frames[].subject_pixels; landmarks as a skeleton "
      "tracker sees them)");
  cmd->add_option("--walk-speed", args->sim.walk_speed_mps,
                  "Walking speed of --leave-view and --crossing, m/s")
      ->capture_default_str();
  cmd->add_option("--crossing", args->sim.cross_at_frame,
                  "From this frame another (seeded) person walks across 1.5 m in front of the "
                  "subject, from beyond one edge of the image to beyond the other");
  cmd->add_flag("--remove-background", args->sim.remove_background,
                "Zero every depth pixel not on the subject, as a sensor SDK's background removal");
  cmd->add_option("--framing", args->sim.framing,
                  "full (the whole body at 2.3-2.7 m) or upper (0.7-1.2 m at chest to eye height, "
                  "head in view, the image's bottom edge cuts the body)")
      ->capture_default_str();
  cmd->add_option("--clothing", args->sim.clothing,
                  "none or loose (a layer 1-4 cm outside the torso and thighs; gt adds "
                  "measurements_outer_cm)")
      ->capture_default_str();
  cmd->add_flag("--scan", args->scan,
                "A fused full-body scan instead of a sequence: the subject still on a turntable "
                "(--motion's first pose; apose unless given), every view's noisy depth in one "
                "cloud, OUT/scan.ply, with the truth in OUT/gt/");
  cmd->add_option("--views", args->fused.views, "Turntable views of --scan")->capture_default_str();
  cmd->add_option("--max-incidence", args->max_incidence_deg,
                  "--scan keeps pixels seen below this incidence, degrees (90: all)")
      ->default_val(70);
  cmd->add_option("--edge-margin", args->fused.edge_margin_px,
                  "--scan drops pixels within this many of a depth edge (default: the sensor "
                  "model's 2 px of edge bleeding; 0: none)");
  cmd->add_flag("--no-rgb", args->no_rgb, "Do not write RGB frames");
  cmd->add_flag("--no-landmarks", args->no_landmarks, "Do not write landmarks.json");
  cmd->callback([args, cmd] {
    if (args->noise != "kinect1" && args->noise != "none") {
      ThrowInputError("--noise " + args->noise, "expected 'kinect1' or 'none'");
    }
    args->sim.noise = args->noise == "kinect1";
    args->sim.motion_options.turn_start_rad = args->start_yaw_deg * std::numbers::pi / 180.0;
    args->sim.rgb = !args->no_rgb;
    args->sim.landmarks = !args->no_landmarks;
    const BodyModel model = LoadModel(args->model.spec, args->model.basis);
    if (args->scan) {
      if (cmd->count("--motion") == 0) args->sim.motion = "apose";
      if (args->max_incidence_deg >= 0)
        args->fused.max_incidence_rad = args->max_incidence_deg * std::numbers::pi / 180.0;
      WriteFusedScan(MakeFusedScan(model, args->model.spec, args->sim, args->fused), args->out);
      std::printf("wrote %s (scan.ply, %d views)\n", args->out.c_str(), args->fused.views);
      return;
    }
    for (const char* option : {"--views", "--max-incidence", "--edge-margin"})
      if (cmd->count(option) > 0) ThrowInputError(option, "goes with --scan");
    ProgressBar bar("simulate", args->sim.frames);
    int frames = 0;
    SimulateSequence(
        model, args->model.spec, args->sim, args->out,
        [&](int done, int) {
          bar.Update(done);
          frames = done;
          RaiseTestInterrupt(done);
        },
        [] { return InterruptRequested(); });
    bar.Finish();
    if (InterruptRequested()) {
      std::fprintf(stderr,
                   "bodies: %s: interrupted by %s after %d of %d frames: a sequence of the "
                   "frames done (gt.json \"interrupted\": true)\n",
                   args->out.c_str(), InterruptSignalName(), frames, args->sim.frames);
    }
    std::printf("wrote %s (%d frames)\n", args->out.c_str(), frames);
  });
}

}  // namespace bodies::app
