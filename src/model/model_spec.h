#pragma once

// Resolves the --model SPEC of the command line to a BodyModel: "default" (the embedded,
// procedurally generated model) or "makehuman:DIR" (a MakeHuman data folder).

#include <string>

#include "model/body_model.h"

namespace bodies {

// basis: "" for the model's default basis ("macro+measure" for MakeHuman). Throws InputError for
// an unknown spec or basis, or a missing/corrupt data folder.
BodyModel LoadModel(const std::string& spec, const std::string& basis = "");

}  // namespace bodies
