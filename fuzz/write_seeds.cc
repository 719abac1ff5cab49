// fuzz_seeds OUT: writes the seed corpus of every fuzz target into OUT/<target>/ (scripts/fuzz.sh
// runs it; nothing here is committed). Where the project writes a format itself, its writer
// makes the seed, so the seeds follow the formats as they change; the rest are small
// hand-written files in the layouts the parsers' headers describe.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "energy/pose_prior.h"
#include "fuzz/mh_fixture.h"
#include "io/landmarks_file.h"
#include "io/pcd.h"
#include "io/ply.h"
#include "io/sequence.h"
#include "model/bvh_export.h"
#include "model/mesh_export.h"
#include "model/primitive_models.h"
#include "pipeline/fit_settings.h"

namespace fs = std::filesystem;

namespace {

fs::path out_root;

void Seed(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path folder = out_root / target;
  fs::create_directories(folder);
  std::ofstream(folder / name, std::ios::binary) << bytes;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes with `write(path)` into a scratch file and returns its bytes.
template <class Write>
std::string Written(const std::string& name, Write&& write) {
  const fs::path path = out_root / ".scratch" / name;
  fs::create_directories(path.parent_path());
  write(path.string());
  return ReadFile(path);
}

std::string Png(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  cv::imencode(".png", image, bytes);
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

void SequenceSeeds() {
  bodies::SequenceInfo info;
  info.fps = 30;
  info.camera.width = 4;
  info.camera.height = 3;
  info.camera.fx = info.camera.fy = 5;
  info.camera.cx = 2;
  info.camera.cy = 1.5;
  info.depth_scale = 0.001;
  info.frames = 1;
  Seed("sequence", "depth_only.json", Written("seq1/sequence.json", [&](const std::string& path) {
         bodies::SequenceWriter(fs::path(path).parent_path().string(), info);
       }));
  info.rgb_pattern = "rgb/%06d.png";
  info.landmarks = "landmarks.json";
  Seed("sequence", "rgb_landmarks.json",
       Written("seq2/sequence.json", [&](const std::string& path) {
         bodies::SequenceWriter(fs::path(path).parent_path().string(), info);
       }));
}

void LandmarksSeeds() {
  bodies::LandmarksFile landmarks;
  landmarks.joints = {"head", "neck", "left_hand"};
  for (int f = 0; f < 2; ++f) {
    bodies::LandmarksFrame frame;
    frame.index = f;
    frame.positions = {Eigen::Vector3d(0, -0.5, 2), Eigen::Vector3d(0, -0.3, 2), std::nullopt};
    frame.confidence = {1.0, 0.5, 0.0};
    landmarks.frames.push_back(frame);
  }
  Seed("landmarks", "two_frames.json", Written("landmarks.json", [&](const std::string& path) {
         bodies::WriteLandmarksFile(path, landmarks);
       }));
}

// Skeleton seeds start with the format byte of fuzz_skeleton.cc: 0 msr20, 1 nite15, 2 kinect2.
void SkeletonSeeds() {
  std::ostringstream msr;
  for (int frame = 0; frame < 2; ++frame)
    for (int j = 0; j < 20; ++j) msr << 0.01 * j << " " << 0.02 * j << " " << 2.5 << " 1\n";
  Seed("skeleton", "msr20.txt", std::string(1, '\0') + msr.str());

  std::ostringstream line;
  line << "1,";
  for (int k = 0; k < 15; ++k) {
    if (k < 11)
      for (int o = 0; o < 10; ++o) line << (o < 9 ? 0.5 : 1) << ",";
    line << 10 * k + 1 << "," << 10 * k + 2 << "," << 2000 + k << "," << (k == 12 ? 0 : 1) << ",";
  }
  Seed("skeleton", "nite15.txt", "\1" + line.str() + "\n" + line.str() + "\nEND\n");

  std::ostringstream ntu;
  ntu << "2\n1\n72057594037931101 0 1 1 1 1 0 0.02 -0.1 2\n25\n";
  for (int j = 0; j < 25; ++j)
    ntu << 0.01 * j << " " << 0.02 * j << " " << 2 + 0.001 * j << " 200 150 900 500 1 0 0 0 "
        << (j == 6 ? 1 : 2) << "\n";
  ntu << "0\n";
  Seed("skeleton", "kinect2.txt", "\2" + ntu.str());
}

void ModelSeeds() {
  const bodies::BodyModel model = bodies::MakeCylinderModel({.rings = 4, .segments = 3});
  std::vector<Eigen::VectorXd> poses(2, Eigen::VectorXd::Zero(model.pose_size()));
  poses[1].setConstant(0.1);
  Seed("bvh", "cylinder.bvh", Written("clip.bvh", [&](const std::string& path) {
         bodies::WriteBvh(path, model, Eigen::VectorXd(), poses, 30.0);
       }));
  Seed("obj", "cylinder.obj", Written("mesh.obj", [&](const std::string& path) {
         bodies::WriteObj(path, model, model.RestVertices(Eigen::VectorXd()));
       }));
  Seed("obj", "groups.obj",
       "# MakeHuman-like\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
       "g body\nf 1/1 2/2 3/3\ng joint-head\nf -1//1 -2//2 -3//3 -4//1\ns off\nusemtl x\n");
  Seed("target", "deltas.target", "# basemesh hm08\n0 0.1 0.2 -0.3\n99 -1e-3 0 +2.5\n\n7 0 0 0\n");
  Seed("mhskel", "minimal.mhskel", bodies::fuzz::kMinimalSkeleton);
  Seed("mhweights", "minimal.json", bodies::fuzz::kMinimalWeights);

  const std::vector<Eigen::VectorXd> training = [&] {
    std::mt19937 random(7);
    std::normal_distribution<double> angle(0.0, 0.3);
    std::vector<Eigen::VectorXd> out(6, Eigen::VectorXd::Zero(model.pose_size()));
    for (Eigen::VectorXd& pose : out)
      for (int k = 6; k < pose.size(); ++k) pose[k] = angle(random);
    return out;
  }();
  Seed("pose_prior", "trained.json", Written("prior.json", [&](const std::string& path) {
         bodies::PosePrior::Train(training).Save(path);
       }));
}

void ConfigSeeds() {
  Seed("fit_config", "defaults.json", bodies::FitConfigJson(bodies::FitSettings{}).dump(2));
  Seed("fit_config", "empty.json", "{}");
}

void PcdSeeds() {
  bodies::PointCloud cloud;
  cloud.width = 4;
  cloud.height = 3;
  for (int k = 0; k < 12; ++k) {
    cloud.points.emplace_back(0.1f * static_cast<float>(k % 4 - 2),
                              0.1f * static_cast<float>(k / 4 - 1),
                              2.0f + 0.01f * static_cast<float>(k));
    cloud.colours.push_back({static_cast<std::uint8_t>(20 * k), 100, 200});
  }
  cloud.points[5].z() = std::nanf("");
  const std::pair<bodies::PcdEncoding, const char*> encodings[] = {
      {bodies::PcdEncoding::kAscii, "ascii.pcd"},
      {bodies::PcdEncoding::kBinary, "binary.pcd"},
      {bodies::PcdEncoding::kBinaryCompressed, "binary_compressed.pcd"}};
  for (const auto& [encoding, name] : encodings) {
    const bodies::PcdEncoding chosen = encoding;  // clang 14 cannot capture a binding
    Seed("pcd", name,
         Written(name, [&](const std::string& path) { bodies::WritePcd(path, cloud, chosen); }));
  }
}

void PlySeeds() {
  Seed("ply", "points.ply", Written("points.ply", [](const std::string& path) {
         bodies::WritePlyPoints(path, {{0, 0, 0}, {0.1, 1.7, 0.2}}, {{0, 1, 0}, {1, 0, 0}});
       }));
  Seed("ply", "mesh.ply",
       "ply\nformat ascii 1.0\ncomment quad\nelement vertex 4\nproperty float x\n"
       "property float y\nproperty float z\nelement face 1\n"
       "property list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
}

void ImageSeeds() {
  Seed("image", "depth16.png", Png(cv::Mat(3, 4, CV_16UC1, cv::Scalar(1234))));
  Seed("image", "rgb8.png", Png(cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  Seed("image", "rgba8.png", Png(cv::Mat(3, 4, CV_8UC4, cv::Scalar(1, 2, 3, 4))));
  Seed("image", "gray8.png", Png(cv::Mat(3, 4, CV_8UC1, cv::Scalar(9))));
  Seed("image", "raw16.raw", std::string(2 * 4 * 3, '\x10'));
  // TUM lists: depth.txt, a NUL, rgb.txt (fuzz_tum.cc).
  Seed("tum", "depth_only.txt", "# depth maps\n# timestamp filename\n1.000 d.png\n1.033 d.png\n");
  Seed(
      "tum", "paired.txt",
      std::string("1.000 d.png\n1.033 d.png\n1.066 d.png\n") + '\0' + "1.001 c.png\n1.040 c.png\n");
}

void EvalSeeds() {
  const std::string frames =
      R"("frames": [{"index": 0, "joints_camera": {"head": [0.01, 0, 2], "neck": [0, 0.2, 2]}},
                    {"index": 1, "joints_camera": {"head": [0, 0, 2.1], "neck": [0, 0.21, 2.1]}}])";
  Seed("eval", "track_only.json",
       R"({"format": "bodies-result/1", "model": "default", )" + frames + "}");
  Seed("eval", "measured.json",
       R"({"format": "bodies-result/1", "model": "default", "measurements_cm": {"chest": 96,
           "waist": 81, "hips": null, "thigh": 54, "upper_arm": 31, "height": 176}, )" +
           frames + "}");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds OUT_FOLDER\n");
    return 2;
  }
  out_root = argv[1];
  SequenceSeeds();
  LandmarksSeeds();
  SkeletonSeeds();
  ModelSeeds();
  ConfigSeeds();
  PcdSeeds();
  PlySeeds();
  ImageSeeds();
  EvalSeeds();
  fs::remove_all(out_root / ".scratch");
  return 0;
}
