// `bodies measure --mesh`, `bodies simulate --scan` and `bodies fit-scan` run as a user would:
// a mesh in the model's topology measures as the model does, bad meshes and scans are refused in
// one line naming the file with nothing written, and a simulated scan goes through fit-scan and
// eval.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "apps/bodies/cli_test_support.h"

namespace bodies::testing {
namespace {

namespace fs = std::filesystem;

nlohmann::json Measured(const std::string& args) {
  const ProgramRun run = RunBodies("measure " + args);
  EXPECT_EQ(run.status, 0) << args << "\n" << run.err;
  return nlohmann::json::parse(run.out)["measurements_cm"];
}

TEST(ScanCli, AMeshInTheModelsTopologyMeasuresAsTheModelDoes) {
  UniqueFolder dir;
  const std::string shape = "--shape measure-waist-circ-incr=0.6";
  for (const char* name : {"body.obj", "body.ply"}) {
    const ProgramRun exported =
        RunBodies("model export " + shape + " --out " + (dir / name).string());
    ASSERT_EQ(exported.status, 0) << exported.err;
  }
  const nlohmann::json truth = Measured(shape);
  for (const char* name : {"body.obj", "body.ply"}) {
    const nlohmann::json m = Measured("--mesh " + (dir / name).string());
    for (const char* site : {"chest", "waist", "hips", "thigh", "upper_arm", "height"})
      EXPECT_NEAR(m[site].get<double>(), truth[site].get<double>(), 0.1) << name << " " << site;
  }
  // The same mesh in centimetres: found to be centimetres by its stature.
  std::ifstream in(dir / "body.obj");
  std::ofstream out(dir / "body_cm.obj");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) == 0) {
      double x, y, z;
      std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z);
      out << "v " << 100 * x << " " << 100 * y << " " << 100 * z << "\n";
    } else {
      out << line << "\n";
    }
  }
  out.close();
  const ProgramRun cm = RunBodies("measure --mesh " + (dir / "body_cm.obj").string());
  ASSERT_EQ(cm.status, 0) << cm.err;
  const nlohmann::json json = nlohmann::json::parse(cm.out);
  EXPECT_DOUBLE_EQ(json["metres_per_unit"].get<double>(), 0.01);
  EXPECT_NEAR(json["measurements_cm"]["waist"].get<double>(), truth["waist"].get<double>(), 0.1);
}

// Each bad input: exit 2, one line "bodies: FILE...: problem", nothing written.
TEST(ScanCli, BadMeshesAndScansAreRefusedInOneLineNamingTheFile) {
  UniqueFolder dir;
  const fs::path quad = dir / "quad.ply";
  std::ofstream(quad) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  const fs::path truncated = dir / "truncated.ply";
  std::ofstream(truncated) << "ply\nformat binary_little_endian 1.0\nelement vertex 1000\n"
                              "property float x\nproperty float y\nproperty float z\n"
                              "end_header\n0123456789";
  const fs::path text = dir / "scan.txt";
  std::ofstream(text) << "1 2 3\n";
  const std::string out = " --out " + (dir / "out").string();
  const struct {
    std::string args, names;
  } cases[] = {
      {"measure --mesh " + (dir / "missing.obj").string(), (dir / "missing.obj").string()},
      {"measure --mesh " + quad.string(), quad.string() + ": has 3 vertices, the model"},
      {"measure --mesh " + truncated.string(), truncated.string()},
      {"measure --mesh " + text.string(), text.string() + ": unknown mesh format"},
      {"fit-scan " + (dir / "missing.ply").string() + out, (dir / "missing.ply").string()},
      {"fit-scan " + quad.string() + out, quad.string() + ": has 3 points"},
      {"fit-scan " + truncated.string() + out, truncated.string()},
      {"fit-scan " + text.string() + out, text.string() + ": unknown scan format"},
      {"fit-scan " + quad.string() + " --up w" + out, "--up w"},
  };
  const auto before = TreeOf(dir.path());
  for (const auto& c : cases) {
    const ProgramRun run = RunBodies(c.args);
    EXPECT_EQ(run.status, 2) << c.args << "\n" << run.err;
    EXPECT_EQ(LineCount(run.err), 1) << c.args << "\n" << run.err;
    EXPECT_NE(run.err.find(c.names), std::string::npos) << c.args << "\n" << run.err;
    EXPECT_EQ(TreeOf(dir.path()), before) << c.args << ": a refused run wrote something";
  }
}

// The default model's subject on an 8-view turntable: fit-scan writes fit's outputs and eval
// compares them with the scan's truth (the girths' accuracy is scan_fit_test's and
// scripts/eval_scan.sh's; here loosely, 2 cm).
TEST(ScanCli, ASimulatedScanIsFittedAndEvaluatedAgainstItsTruth) {
  UniqueFolder dir;
  const ProgramRun simulated =
      RunBodies("simulate --scan --views 8 --seed 5 --out " + (dir / "scan").string());
  ASSERT_EQ(simulated.status, 0) << simulated.err;
  for (const char* file : {"scan/scan.ply", "scan/gt/gt.json", "scan/gt/body_rest.obj"})
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  const ProgramRun fit = RunBodies("fit-scan " + (dir / "scan" / "scan.ply").string() + " --out " +
                                   (dir / "fit").string());
  ASSERT_EQ(fit.status, 0) << fit.err;
  for (const char* file : {"result.json", "body_rest.obj", "body.glb", "tags.svg", "report.html"})
    EXPECT_TRUE(fs::exists(dir / "fit" / file)) << file;
  const nlohmann::json result = ReadJson(dir / "fit" / "result.json");
  EXPECT_EQ(result["quality"]["verdict"], "good");
  EXPECT_EQ(result["frames"].size(), 1u);
  const ProgramRun eval =
      RunBodies("eval " + (dir / "fit").string() + " " + (dir / "scan").string() + " --json-only");
  ASSERT_EQ(eval.status, 0) << eval.err;
  const nlohmann::json accuracy = nlohmann::json::parse(eval.out)["accuracy_cm"];
  for (const char* site : {"chest", "waist", "hips", "thigh", "upper_arm"})
    EXPECT_LT(accuracy[site]["mean_absolute_error"].get<double>(), 2.0) << site;
  // The page compares with the truth beside the scan.
  EXPECT_NE(ReadText(dir / "fit" / "report.html").find("ISO 20685-1"), std::string::npos);
}

}  // namespace
}  // namespace bodies::testing
