#include "sim/subject.h"

#include <map>
#include <random>
#include <vector>

#include "core/error.h"
#include "model/mesh_export.h"

namespace bodies {

void SubjectOptions::Check() const {
  if (kind != "random" && kind != "mean") {
    ThrowInputError("--subject " + kind, "unknown subject (expected 'random' or 'mean')");
  }
  if (!(active_probability >= 0 && active_probability <= 1 && max_weight >= 0 && max_weight <= 1 &&
        bumps >= 0 && bump_amplitude_m >= 0 && bump_radius_m > 0)) {
    ThrowInputError("subject options", "probabilities and weights must lie in [0, 1], sizes >= 0");
  }
}

std::string BlendshapeGroup(const std::string& name) {
  static const char* const kSuffixes[] = {"-decr", "-incr",     "-min",   "-max", "-female",
                                          "-male", "-uncommon", "-ideal", "-old"};
  for (const char* suffix : kSuffixes) {
    const std::string s(suffix);
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      return name.substr(0, name.size() - s.size());
    }
  }
  if (name.rfind("race-", 0) == 0) return "race";
  return name;
}

Subject MakeSubject(const BodyModel& model, const SubjectOptions& options, std::uint64_t seed) {
  options.Check();
  Subject subject;
  subject.shape = Eigen::VectorXd::Zero(model.num_shapes());
  subject.displacement = Eigen::VectorXd::Zero(3 * model.num_vertices());
  if (options.kind == "mean") return subject;

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // Groups in name order, so that the draw does not depend on the order of the basis.
  std::map<std::string, std::vector<int>> groups;
  for (int k = 0; k < model.num_shapes(); ++k)
    groups[BlendshapeGroup(model.blendshape_names[k])].push_back(k);
  for (const auto& [group, members] : groups) {
    if (uniform(rng) >= options.active_probability) continue;
    const int pick =
        members[static_cast<std::size_t>(uniform(rng) * members.size()) % members.size()];
    subject.shape[pick] = options.max_weight * uniform(rng);
  }

  if (options.bumps > 0) {
    const Eigen::VectorXd rest = model.RestVertices(subject.shape);
    const Eigen::VectorXd normals = AreaWeightedVertexNormals(model, rest);
    const int nv = model.num_vertices();
    std::uniform_int_distribution<int> vertex(0, nv - 1);
    const double inv_two_sigma2 = 1.0 / (2 * options.bump_radius_m * options.bump_radius_m);
    for (int b = 0; b < options.bumps; ++b) {
      const Eigen::Vector3d centre = rest.segment<3>(3 * vertex(rng));
      const double amplitude = options.bump_amplitude_m * (2 * uniform(rng) - 1);
      for (int i = 0; i < nv; ++i) {
        const double d2 = (rest.segment<3>(3 * i) - centre).squaredNorm();
        subject.displacement.segment<3>(3 * i) +=
            amplitude * std::exp(-d2 * inv_two_sigma2) * normals.segment<3>(3 * i);
      }
    }
  }
  return subject;
}

BodyModel ModelOfSubject(const BodyModel& model, const Subject& subject) {
  BodyModel out = model;
  out.vertex_mean += subject.displacement;
  return out;
}

}  // namespace bodies
