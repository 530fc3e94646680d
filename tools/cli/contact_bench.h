#pragma once
// The contact part of largesteps bench: drape-sphere and fold, with and without self-contact,
// at several resolutions, timed with the default solver on one thread.

#include <nlohmann/json.hpp>
#include <vector>

#include "scenes/built_in_scenes.h"

namespace largesteps::tools {

// Prints the table and the self-contact cost ratios; returns false when a run failed (a failed
// frame, a non-finite state or a particle inside an obstacle). Appends one entry per run to
// `runs`.
bool runContactBench(const samples::SceneOptions& base, const std::vector<int>& resolutions,
                     int frames, nlohmann::json& runs);

}  // namespace largesteps::tools
