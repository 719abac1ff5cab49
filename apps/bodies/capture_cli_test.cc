// `bodies capture` and `bodies fit --live` end to end, without a Kinect: libfreenect's fake
// device (the fakenect library of libfreenect-bin, first on LD_LIBRARY_PATH) plays a dump the
// test makes from simulated frames turned into the Kinect's raw 11-bit values
// (capture/fakenect_dump.h). Skipped when the fake device was not found at configure time.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/bodies/cli_test_support.h"
#include "capture/fakenect_dump.h"
#include "capture/kinect_depth.h"
#include "io/sequence.h"
#include "model/default_model.h"
#include "sim/simulator.h"

namespace {

namespace fs = std::filesystem;
using bodies::Image;
using bodies::testing::LineCount;
using bodies::testing::ProgramRun;
using bodies::testing::ReadJson;
using bodies::testing::RunBodies;
using bodies::testing::UniqueFolder;

constexpr int kFrames = 10;      // of the capture test
constexpr int kLiveFrames = 60;  // of the live fit: 2 s of a Kinect, past the first frame's search

#ifdef BODIES_FAKENECT_DIR
constexpr const char* kFakenectDir = BODIES_FAKENECT_DIR;
#else
constexpr const char* kFakenectDir = "";
#endif

#define SKIP_WITHOUT_FAKENECT()                                                                 \
  if (std::string(kFakenectDir).empty())                                                        \
  GTEST_SKIP() << "libfreenect's fake device (libfreenect-bin) was not found when configured; " \
                  "scripts/setup.sh installs it"

// The environment that puts the fake device in front of the program.
std::string Fakenect(const fs::path& dump) {
  return "FAKENECT_PATH=" + dump.string() + " LD_LIBRARY_PATH=" + kFakenectDir;
}

// A turn of the default model seen by a Kinect at 640x480 with its own depth camera, as the raw
// values the device would send; the dump plays it at 30 fps.
std::vector<Image<std::uint16_t>> SimulatedRawFrames(const fs::path& folder, int frames) {
  bodies::SimulatorOptions options;
  options.frames = frames;
  options.seed = 7;
  options.rgb = false;
  options.landmarks = false;
  options.camera = bodies::KinectDepthCamera();
  bodies::SimulateSequence(bodies::DefaultBodyModel(), "default", options,
                           (folder / "sim").string());
  bodies::SequenceReader reader((folder / "sim").string());
  std::vector<Image<std::uint16_t>> raw(static_cast<std::size_t>(frames));
  Image<std::uint16_t> depth;
  for (int f = 0; f < frames; ++f) {
    reader.ReadDepth(f, depth);
    raw[f].Resize(depth.width(), depth.height());
    for (std::size_t k = 0; k < depth.size(); ++k)
      raw[f].data()[k] = bodies::KinectMmToRaw(depth.data()[k]);
  }
  bodies::WriteFakenectDump((folder / "dump").string(), raw, 30);
  return raw;
}

// Frames whose depth sweeps the Kinect's range, 0.5-4.5 m, with a hole (no measurement) in every
// seventh pixel: every raw value the conversion meets, as a Kinect would send them.
std::vector<Image<std::uint16_t>> RampRawFrames(int frames, std::vector<Image<std::uint16_t>>* mm) {
  std::vector<Image<std::uint16_t>> raw(static_cast<std::size_t>(frames));
  mm->assign(static_cast<std::size_t>(frames), Image<std::uint16_t>());
  for (int f = 0; f < frames; ++f) {
    raw[f].Resize(bodies::kFakenectWidth, bodies::kFakenectHeight);
    (*mm)[f].Resize(bodies::kFakenectWidth, bodies::kFakenectHeight);
    for (int y = 0; y < raw[f].height(); ++y) {
      for (int x = 0; x < raw[f].width(); ++x) {
        const int k = y * raw[f].width() + x;
        const auto depth = static_cast<std::uint16_t>(
            (k + f) % 7 == 0 ? 0 : 500 + (x * 7 + y * 13 + f * 101) % 4000);
        (*mm)[f](x, y) = depth;
        raw[f](x, y) = bodies::KinectMmToRaw(depth);
      }
    }
  }
  return raw;
}

// Whether the sequence at `seq` holds exactly the millimetres of the raw frames served.
void ExpectFramesAsServed(const fs::path& seq, const std::vector<Image<std::uint16_t>>& raw) {
  bodies::SequenceReader reader(seq.string());
  ASSERT_EQ(reader.num_frames(), static_cast<int>(raw.size()));
  Image<std::uint16_t> depth;
  for (int f = 0; f < reader.num_frames(); ++f) {
    reader.ReadDepth(f, depth);
    int differ = 0;
    int measured = 0;
    for (std::size_t k = 0; k < depth.size(); ++k) {
      differ += depth.data()[k] != bodies::KinectRawToMm(raw[f].data()[k]);
      measured += depth.data()[k] != 0;
    }
    EXPECT_EQ(differ, 0) << "frame " << f;
    EXPECT_GT(measured, 100000) << "frame " << f;  // not an empty frame
  }
}

TEST(CaptureCli, RecordsTheFakeKinectsFramesAsServed) {
  SKIP_WITHOUT_FAKENECT();
  UniqueFolder dir;
  std::vector<Image<std::uint16_t>> mm;
  const std::vector<Image<std::uint16_t>> raw = RampRawFrames(kFrames, &mm);
  // Played ten times faster than a Kinect: the pace is the live test's business.
  bodies::WriteFakenectDump((dir / "dump").string(), raw, 300);
  const ProgramRun run =
      RunBodies("capture --out " + (dir / "seq").string(), Fakenect(dir / "dump"));
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("10 frames"), std::string::npos) << run.out;
  const nlohmann::json info = ReadJson(dir / "seq" / "sequence.json");
  EXPECT_EQ(info["frames"], kFrames);
  EXPECT_NEAR(info["intrinsics"]["fx"].get<double>(), 575.8, 0.05);
  EXPECT_EQ(info["depth_scale"], 0.001);
  EXPECT_EQ(info["rgb"], nullptr);
  ExpectFramesAsServed(dir / "seq", raw);
  // And within the Kinect's quantization of the depth the raw values stood for: half a raw
  // step, 30 mm at most at 4.5 m.
  bodies::SequenceReader reader((dir / "seq").string());
  Image<std::uint16_t> depth;
  reader.ReadDepth(kFrames - 1, depth);
  int worst = 0;
  for (std::size_t k = 0; k < depth.size(); ++k) {
    const int truth = mm.back().data()[k];
    worst = std::max(worst, std::abs(depth.data()[k] - truth));
    if (truth == 0) {
      EXPECT_EQ(depth.data()[k], 0);
    }
  }
  EXPECT_LE(worst, 30);
}

TEST(CaptureCli, FramesStopsTheCaptureAndSigtermKeepsTheFramesSoFar) {
  SKIP_WITHOUT_FAKENECT();
  UniqueFolder dir;
  std::vector<Image<std::uint16_t>> raw(6, Image<std::uint16_t>(640, 480, 900));
  bodies::WriteFakenectDump((dir / "dump").string(), raw, 300);
  ProgramRun run =
      RunBodies("capture --frames 4 --out " + (dir / "four").string(), Fakenect(dir / "dump"));
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(ReadJson(dir / "four" / "sequence.json")["frames"], 4);
  run = RunBodies("capture --out " + (dir / "cut").string(),
                  Fakenect(dir / "dump") + " BODIES_TEST_SIGTERM_AFTER_FRAMES=3");
  EXPECT_EQ(run.status, 128 + 15) << run.err;
  EXPECT_NE(run.err.find("SIGTERM after 3 frames"), std::string::npos) << run.err;
  EXPECT_EQ(ReadJson(dir / "cut" / "sequence.json")["frames"], 3);
}

// Without a device: one line naming the Kinect, exit 2, nothing written (capture and fit --live).
TEST(CaptureCli, NoKinectIsOneLineAndNothingWritten) {
  UniqueFolder dir;
  ProgramRun run = RunBodies("capture --out " + (dir / "seq").string(), "FAKENECT_PATH=");
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_EQ(LineCount(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("kinect"), std::string::npos) << run.err;
  run =
      RunBodies("fit --live --out " + (dir / "r").string() + " --record " + (dir / "rec").string());
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_EQ(LineCount(run.err), 1) << run.err;
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

// An .oni file that is missing or not a recording (OpenNI2 built in or not): one line naming it.
TEST(CaptureCli, BadOniFileIsOneLineNamingIt) {
  UniqueFolder dir;
  std::ofstream(dir / "bad.oni") << "not a recording\n";
  for (const std::string name : {"missing.oni", "bad.oni"}) {
    const std::string file = (dir / name).string();
    const ProgramRun run =
        RunBodies("capture --device " + file + " --out " + (dir / "seq").string());
    EXPECT_EQ(run.status, 2) << run.err;
    EXPECT_EQ(LineCount(run.err), 1) << run.err;
    EXPECT_NE(run.err.find(file), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(dir / "seq"));
  }
}

TEST(CaptureCli, BadDumpIsOneLineNamingTheFile) {
  SKIP_WITHOUT_FAKENECT();
  UniqueFolder dir;
  fs::create_directories(dir / "empty");
  ProgramRun run = RunBodies("capture --out " + (dir / "seq").string(), Fakenect(dir / "empty"));
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_EQ(LineCount(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("INDEX.txt"), std::string::npos) << run.err;
  std::vector<Image<std::uint16_t>> raw(2, Image<std::uint16_t>(640, 480, 900));
  bodies::WriteFakenectDump((dir / "dump").string(), raw, 30);
  fs::resize_file(dir / "dump" / "d-1.033333-1.pgm", 100);
  run = RunBodies("capture --out " + (dir / "seq").string(), Fakenect(dir / "dump"));
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_EQ(LineCount(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("d-1.033333-1.pgm"), std::string::npos) << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;  // fakenect's own stdout lines never came
  EXPECT_FALSE(fs::exists(dir / "seq"));
}

// The fit tracks while the fake Kinect plays at 30 fps: it takes the newest frame each time and
// drops the ones it had no time for; every captured frame is either tracked or dropped, and the
// recording holds all of them as served.
TEST(CaptureCli, FitLiveCountsCapturedTrackedAndDroppedFrames) {
  SKIP_WITHOUT_FAKENECT();
  UniqueFolder dir;
  // BODIES_CAPTURE_TEST_LIVE_FRAMES=N plays a longer turn (the note's measurement).
  const char* frames_env = std::getenv("BODIES_CAPTURE_TEST_LIVE_FRAMES");
  const int frames =
      frames_env != nullptr && std::atoi(frames_env) > 0 ? std::atoi(frames_env) : kLiveFrames;
  const std::vector<Image<std::uint16_t>> raw = SimulatedRawFrames(dir.path(), frames);
  const ProgramRun run = RunBodies("fit --live --out " + (dir / "r").string() + " --record " +
                                       (dir / "rec").string() + " --threads 2",
                                   Fakenect(dir / "dump"));
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json result = ReadJson(dir / "r" / "result.json");
  const nlohmann::json& live = result["live"];
  const int captured = live["captured"];
  const int tracked = live["tracked"];
  const int dropped = live["dropped"];
  std::printf("fit --live on the fake Kinect: %d captured, %d tracked, %d dropped\n", captured,
              tracked, dropped);
  EXPECT_EQ(captured, frames);
  EXPECT_EQ(tracked + dropped, captured);
  EXPECT_EQ(static_cast<int>(result["frames"].size()), tracked);
  // The first frame (the person search) and the camera's last at least; a frame of the default
  // model at 640x480 takes longer than the camera's 33 ms on 2 cores, so some are dropped.
  EXPECT_GE(tracked, 2);
  EXPECT_GE(dropped, 1);
  // The frames tracked are the capture's, in order, the last one the camera's last.
  const std::vector<int> index = live["capture_index"];
  ASSERT_EQ(static_cast<int>(index.size()), tracked);
  for (std::size_t k = 1; k < index.size(); ++k) EXPECT_GT(index[k], index[k - 1]);
  EXPECT_EQ(index.back(), frames - 1);
  EXPECT_GE(result["quality"]["frames_tracked"].get<int>(), 1);
  ExpectFramesAsServed(dir / "rec", raw);
  // BODIES_CAPTURE_TEST_KEEP=DIR keeps the dump, the result and the recording there, for the
  // measurements of docs/2026-12-20-live-capture.md.
  if (const char* keep = std::getenv("BODIES_CAPTURE_TEST_KEEP"); keep != nullptr && *keep) {
    fs::remove_all(keep);
    fs::copy(dir.path(), keep, fs::copy_options::recursive);
  }
}

}  // namespace
