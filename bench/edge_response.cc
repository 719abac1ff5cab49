// Where the sensor puts a body's outline, against where the body's outline truly is: renders the
// TRUE shape at the TRUE pose of every Nth frame of a simulated sequence (gt/gt.json; simulate
// it without --displacement, the model cannot show the bumps), and for each boundary pixel of
// the render walks along its outward 2D normal through the sequence's depth frame to the
// outermost pixel that holds the person's depth (within 0.2 m of the render). Prints that edge
// offset (pixels, + = outwards) binned by the grazing band: the number of pixels inwards from the
// render's boundary whose incidence angle (face normal against the viewing ray) exceeds
// --max-incidence-deg, the angle above which a Kinect v1 returns nothing. The calibration of
// TrackerOptions::outline_edge_bleed_px. One table per group of body parts (trunk, arms, legs:
// BodyPartOfVertices of the boundary pixel's triangle), since a thin limb's rim differs.
//
// Usage: edge_response SEQ --model SPEC [--basis NAME] [--every N] [--max-incidence-deg A]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/sequence.h"
#include "model/model_spec.h"
#include "model/skinning.h"
#include "pipeline/session.h"
#include "sim/rasterizer.h"
#include "vision/region_gradient.h"

int main(int argc, char** argv) {
  CLI::App app("Sensor edge offset against the true outline, by grazing band width");
  std::string sequence, spec = "default", basis;
  int every = 10;
  double max_incidence_deg = 75.0;
  app.add_option("sequence", sequence)->required();
  app.add_option("--model", spec);
  app.add_option("--basis", basis);
  app.add_option("--every", every)->check(CLI::PositiveNumber);
  app.add_option("--max-incidence-deg", max_incidence_deg);
  CLI11_PARSE(app, argc, argv);
  try {
    using namespace bodies;
    const BodyModel model = LoadModel(spec, basis);
    const Eigen::VectorXd truth = ShapeFromGroundTruth(model, sequence);
    const std::string gt_path = sequence + "/gt/gt.json";
    std::ifstream gt_file(gt_path);
    if (!gt_file) ThrowInputError(gt_path, "cannot open");
    const nlohmann::json gt = nlohmann::json::parse(gt_file);
    SequenceReader reader(sequence);
    const PinholeCamera& camera = reader.info().camera;
    Skinner skinner(model);
    skinner.SetShape(truth);
    RasterizerOptions raster_options;
    raster_options.render_normals = true;
    Rasterizer rasterizer(raster_options);
    RenderBuffers render;
    Image<std::uint16_t> depth_mm;
    Image<float> region(camera.width, camera.height);
    RegionGradient gradient;
    Eigen::VectorXd posed;
    std::vector<Eigen::Vector2i> boundary;
    const double cos_max = std::cos(max_incidence_deg * std::numbers::pi / 180);
    constexpr int kBands = 6;  // 0..4 grazing pixels, 5 = 5 or more
    constexpr int kInside = 6, kOutside = 5;
    constexpr int kBins = kInside + kOutside + 1;
    constexpr int kGroups = 3;  // trunk, arms, legs
    const char* const group_names[kGroups] = {"trunk", "arms", "legs"};
    const std::vector<BodyPart> vertex_part = BodyPartOfVertices(model);
    auto group_of = [&](const Eigen::Vector2i& p) {
      const BodyPart part = vertex_part[model.triangles[render.triangle_id(p.x(), p.y())][0]];
      return part == BodyPart::kTrunk                                    ? 0
             : part == BodyPart::kLeftArm || part == BodyPart::kRightArm ? 1
                                                                         : 2;
    };
    long count[kGroups][kBands] = {};
    long at[kGroups][kBands][kBins] = {};  // histogram of the edge offset, -kInside..kOutside
    auto grazing = [&](const Eigen::Vector2i& p) {
      if (!render.triangle_id.InBounds(p.x(), p.y()) || render.triangle_id(p.x(), p.y()) < 0)
        return false;
      const Eigen::Vector3d ray = camera.Unproject(p.x(), p.y(), 1.0).normalized();
      return std::abs(render.normal(p.x(), p.y()).cast<double>().dot(ray)) < cos_max;
    };
    for (int f = 0; f < reader.num_frames(); f += every) {
      const std::vector<double> values = gt["frames"][f]["pose"];
      skinner.SetPose(Eigen::Map<const Eigen::VectorXd>(values.data(),
                                                        static_cast<Eigen::Index>(values.size())));
      skinner.PoseVertices(posed);
      MeshView view;
      view.vertices = std::span<const double>(posed.data(), static_cast<std::size_t>(posed.size()));
      view.triangles = model.triangles;
      rasterizer.Render(camera, Eigen::Isometry3d::Identity(), std::span<const MeshView>(&view, 1),
                        render);
      reader.ReadDepth(f, depth_mm);
      boundary.clear();
      for (int y = 0; y < camera.height; ++y) {
        for (int x = 0; x < camera.width; ++x) {
          const bool on = render.triangle_id(x, y) >= 0;
          region(x, y) = on ? 1.0f : 0.0f;
          if (!on || x <= 8 || y <= 8 || x >= camera.width - 9 || y >= camera.height - 9) continue;
          bool edge = false;
          for (int dy = -1; dy <= 1 && !edge; ++dy)
            for (int dx = -1; dx <= 1 && !edge; ++dx) edge = render.triangle_id(x + dx, y + dy) < 0;
          if (edge) boundary.emplace_back(x, y);
        }
      }
      gradient.Compute(region, boundary, 2.0);
      for (const Eigen::Vector2i& b : boundary) {
        const Eigen::Vector2f n = gradient.OutwardNormal(b, 1e-4f);
        if (n.squaredNorm() == 0) continue;
        const float z0 = render.depth_m(b.x(), b.y());
        auto pixel = [&](int k) {
          return Eigen::Vector2i(static_cast<int>(std::lround(b.x() + k * n.x())),
                                 static_cast<int>(std::lround(b.y() + k * n.y())));
        };
        int band = 0;
        while (band < kBands - 1 && grazing(pixel(-band))) ++band;
        int edge = -kInside - 1;
        for (int k = -kInside; k <= kOutside; ++k) {
          const Eigen::Vector2i p = pixel(k);
          const double z = depth_mm(p.x(), p.y()) * reader.info().depth_scale;
          if (z > 0 && std::abs(z - z0) < 0.2) edge = k;
        }
        if (edge < -kInside) continue;  // no person data on the line (an occluded outline)
        const int group = group_of(b);
        ++count[group][band];
        ++at[group][band][edge + kInside];
      }
    }
    // The last bin also holds other parts of the person within reach (an arm beside the torso,
    // the other leg): the mean leaves it out.
    for (int group = 0; group < kGroups; ++group) {
      std::printf(
          "%s\ngrazing px   pixels  mean edge (px, without the last bin)   histogram %% of "
          "%d..%+d\n",
          group_names[group], -kInside, kOutside);
      for (int band = 0; band < kBands; ++band) {
        if (count[group][band] == 0) continue;
        double sum = 0, n = 0;
        for (int k = 0; k < kBins - 1; ++k) {
          sum += static_cast<double>(at[group][band][k]) * (k - kInside);
          n += static_cast<double>(at[group][band][k]);
        }
        std::printf("%s%-9d %8ld %+10.2f                         ",
                    band == kBands - 1 ? ">=" : "  ", band, count[group][band],
                    n > 0 ? sum / n : 0.0);
        for (int k = 0; k < kBins; ++k)
          std::printf(" %4.1f",
                      100.0 * static_cast<double>(at[group][band][k]) / count[group][band]);
        std::printf("\n");
      }
    }
  } catch (const bodies::InputError& e) {
    std::fprintf(stderr, "edge_response: %s\n", e.what());
    return 2;
  }
  return 0;
}
