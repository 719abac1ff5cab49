#pragma once

// A minimal valid MakeHuman rig (model/makehuman.h: rigs/game_engine.mhskel and
// rigs/weights.game_engine.json) for the .mhskel and weights targets and their seeds.

namespace bodies::fuzz {

inline constexpr const char* kMinimalSkeleton = R"({
  "joints": {"j0": [0, 1], "j1": [2], "j2": [3]},
  "planes": {"p": ["j0", "j1", "j2"]},
  "bones": {
    "Root": {"parent": null, "head": "j0", "tail": "j1", "roll": 0.0},
    "pelvis": {"parent": "Root", "head": "j0", "tail": "j1", "rotation_plane": "p"},
    "spine_01": {"parent": "pelvis", "head": "j1", "tail": "j2", "roll": 0.5}
  }
})";

inline constexpr const char* kMinimalWeights = R"({
  "weights": {"pelvis": [[0, 1.0], [1, 0.5]], "spine_01": [[2, 1.0], [1, 0.5]]}
})";

}  // namespace bodies::fuzz
