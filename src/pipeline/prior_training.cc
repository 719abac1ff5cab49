#include "pipeline/prior_training.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <mutex>
#include <system_error>

#include "core/error.h"
#include "core/parallel.h"
#include "core/rotation.h"
#include "io/bvh_reader.h"

namespace bodies {
namespace {

namespace fs = std::filesystem;

// Clips are read and retargeted one per task: a clip is the natural unit of work (0.1-3 MB of
// text each), and results are kept per clip so that their order does not depend on scheduling.
constexpr std::size_t kClipsPerTask = 1;
// Entries of the pose vector before the joint angles (root translation and rotation), and the
// angles per tracked bone (model/skinning.h).
constexpr int kRootSize = 6;
constexpr int kAnglesPerBone = 3;

bool IsBvh(const fs::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".bvh";
}

// Every frame_stride-th frame of the clip from its first retargeted frame on (options.retarget):
// retargeting at fps / stride puts output frame i exactly on clip frame start + i * stride (no
// interpolation).
std::vector<Eigen::VectorXd> ClipPoses(const std::string& path, const BodyModel& model,
                                       const PriorTrainingOptions& options) {
  const BvhClip clip = ReadBvh(path);
  if (options.retarget.start_frame >= clip.num_frames()) {
    ThrowInputError(path, "no frame after the first " +
                              std::to_string(options.retarget.start_frame) + " skipped");
  }
  const int usable = clip.num_frames() - FirstRetargetedFrame(clip, options.retarget);
  const int frames = (usable - 1) / options.frame_stride + 1;
  Motion motion =
      RetargetBvh(clip, model, frames, clip.fps() / options.frame_stride, options.retarget);
  // RetargetBvh unwraps each angle against the previous frame so that a motion plays smoothly;
  // over a long clip that lets angles drift by multiples of 2 pi (and jump between the two Euler
  // branches of one rotation). The prior needs one representation per rotation: the principal
  // branch, middle angle in [-pi/2, pi/2], which is also what rest-near tracking poses use.
  for (Eigen::VectorXd& pose : motion.poses) {
    for (Eigen::Index c = kRootSize; c + kAnglesPerBone <= pose.size(); c += kAnglesPerBone) {
      pose.segment<kAnglesPerBone>(c) = MatrixToEuler(
          EulerOrder::kXYZ, EulerToMatrix(EulerOrder::kXYZ, pose.segment<kAnglesPerBone>(c)));
    }
  }
  return std::move(motion.poses);
}

}  // namespace

std::vector<std::string> FindBvhClips(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) ThrowInputError(folder, "no such folder");
  std::vector<std::string> files;
  fs::recursive_directory_iterator it(folder, fs::directory_options::follow_directory_symlink, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec) && IsBvh(it->path())) files.push_back(it->path().string());
  }
  if (ec) ThrowInputError(folder, "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) ThrowInputError(folder, "no .bvh file in the folder or below it");
  return files;
}

void PriorTrainingOptions::Check() const {
  if (frame_stride < 1) ThrowInputError("PriorTrainingOptions", "frame_stride must be at least 1");
  retarget.Check();
  pca.Check();
}

std::vector<Eigen::VectorXd> PosesFromBvhFolder(const BodyModel& model, const std::string& folder,
                                                const PriorTrainingOptions& options,
                                                PriorTrainingSummary* summary,
                                                const ClipProgress& progress) {
  options.Check();
  const std::vector<std::string> files = FindBvhClips(folder);
  std::vector<std::vector<Eigen::VectorXd>> clip_poses(files.size());
  std::vector<std::string> problems(files.size());  // empty = read fine
  std::mutex progress_mutex;
  int clips_done = 0;
  ParallelFor(files.size(), kClipsPerTask, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      try {
        clip_poses[i] = ClipPoses(files[i], model, options);
      } catch (const InputError& e) {
        problems[i] = e.what();
      }
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++clips_done, static_cast<int>(files.size()));
      }
    }
  });

  PriorTrainingSummary local;
  std::vector<Eigen::VectorXd> poses;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!problems[i].empty()) {
      // The first bad clip in sorted order, whatever the thread schedule.
      if (!options.skip_bad_files) throw InputError(problems[i]);
      local.skipped.push_back(problems[i]);
      continue;
    }
    local.clips.push_back(files[i]);
    poses.insert(poses.end(), std::make_move_iterator(clip_poses[i].begin()),
                 std::make_move_iterator(clip_poses[i].end()));
  }
  if (local.clips.empty()) ThrowInputError(folder, "no readable .bvh file in the folder");
  local.poses = static_cast<int>(poses.size());
  if (summary != nullptr) *summary = std::move(local);
  return poses;
}

PosePrior TrainPriorFromBvh(const BodyModel& model, const std::string& folder,
                            const PriorTrainingOptions& options, PriorTrainingSummary* summary,
                            const ClipProgress& progress) {
  const std::vector<Eigen::VectorXd> poses =
      PosesFromBvhFolder(model, folder, options, summary, progress);
  PosePrior prior = PosePrior::Train(poses, options.pca);
  prior.bone_names = TrackedBoneNames(model);
  return prior;
}

std::vector<std::string> TrackedBoneNames(const BodyModel& model) {
  std::vector<std::string> names;
  names.reserve(model.tracked_bones.size());
  for (int bone : model.tracked_bones) names.push_back(model.skeleton.bone_names[bone]);
  return names;
}

}  // namespace bodies
