#pragma once
// The coupling part of largesteps bench: the hammock holding a box, then a ball, from 0.05 kg
// to 50 kg on the same cloth, timed with the default solver on one thread.

#include <nlohmann/json.hpp>
#include <vector>

#include "scenes/built_in_scenes.h"

namespace largesteps::tools {

// Prints one row per body and mass: whether the body settled (its largest speed over the last second
// under 1 cm/s), its height range over that second, and the cost. Returns false when a run
// failed (a failed frame, a non-finite state, a body thrown out or through). Appends one entry
// per run to `runs`.
bool runCouplingBench(const samples::SceneOptions& base, const std::vector<double>& masses,
                      int frames, nlohmann::json& runs);

}  // namespace largesteps::tools
