#pragma once

// Test support for the motion tests: a stick-figure BodyModel with the MakeHuman game_engine
// bone names and hierarchy in an A-pose (arms 45 degrees down), adult proportions picked by
// hand (not taken from MakeHuman data). Every bone but the root is tracked. One vertex per
// bone (at the middle of the bone, fully weighted to it) keeps the model consistent; the 15
// tracker landmarks sit on the bone heads of DESIGN.md's joints.

#include "model/body_model.h"

namespace bodies::testing {

// Bone rolls vary per bone on purpose, so that motions cannot rely on bone frames being
// aligned with the model axes.
BodyModel MakeStickFigureModel();

}  // namespace bodies::testing
