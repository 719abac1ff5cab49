#include "model/model_spec.h"

#include "core/error.h"
#include "model/default_model.h"
#include "model/makehuman.h"

namespace bodies {

BodyModel LoadModel(const std::string& spec, const std::string& basis) {
  constexpr const char* kMakeHumanPrefix = "makehuman:";
  if (spec == "default" || spec.empty()) {
    if (!basis.empty() && basis != "default") {
      ThrowInputError("--basis " + basis, "the default model has one basis, 'default'");
    }
    return DefaultBodyModel();
  }
  if (spec.rfind(kMakeHumanPrefix, 0) == 0) {
    MakeHumanOptions options;
    options.basis = basis.empty() ? "macro+measure" : basis;
    return LoadMakeHumanModel(spec.substr(std::string(kMakeHumanPrefix).size()), options);
  }
  ThrowInputError("--model " + spec, "unknown model (expected 'default' or 'makehuman:DIR')");
}

}  // namespace bodies
