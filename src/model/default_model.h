#pragma once

// The embedded default body model (issue 3): a parametric human that `bodies` generates itself
// from anthropometric proportions, so that demo, simulate and fit work with nothing downloaded
// and the project holds no MakeHuman data. It is also a second body model, independent of
// MakeHuman, so fitting one to sequences rendered from the other tests the pipeline without the
// model being the truth by construction.
//
// Construction (default_model_body.h, default_model_mesh.h): lofted superelliptic tubes along a
// skeleton of median-adult proportions, joined by smooth unions into one implicit function,
// meshed once by marching tetrahedra, simplified by edge collapse and relaxed on the surface.
// Frame and units as MakeHuman's in metres: Y up, facing +Z, +X the person's left, soles at y = 0,
// A-pose (arms 45 degrees below horizontal). Bones use MakeHuman's game_engine names; the 15
// tracker landmarks sit at the same anatomical points (shoulder/elbow/hand/hip/knee/foot = heads
// of upperarm/lowerarm/hand/thigh/calf/foot). Blendshapes are named like MakeHuman's modifiers
// (height-min/max, weight-min/max, muscle-min/max, gender-female/male, measure-*-circ-decr/incr,
// measure-shoulder-dist-decr/incr), each a linear displacement field with weight in [0, 1].

#include "model/body_model.h"

namespace bodies {

// Generated once on first use (thread-safe), then shared. name = basis_name = "default".
const BodyModel& DefaultBodyModel();

// A fresh generation (bit-identical on every call; a few hundred milliseconds).
BodyModel MakeDefaultBodyModel();

}  // namespace bodies
