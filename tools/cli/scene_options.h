#pragma once
// Flags shared by every command that builds a scene.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arguments.h"
#include "scenes/built_in_scenes.h"

namespace largesteps::tools {

// What the command line says of a run beyond samples::SceneOptions: settings that apply to the
// cloths of a scene file too (the file decides everything else), and frame hitches.
struct RunConditions {
  std::optional<double> budgetMs;      // CPU ms per frame for every cloth (0: none)
  std::optional<double> maxStretch;    // strain limiting's bounds for every cloth
  std::optional<double> maxCompression;
  std::optional<int> threads;  // threads of a step for every cloth, scene files included
  std::vector<std::pair<int, double>> hitches;  // (frame, seconds): that frame lasts this long
  // The budget reads a deterministic clock (frame_budget.h WorkClock): ms per attempt and per CG
  // iteration. A budgeted run is then the same on every machine and every run.
  std::optional<std::pair<double, double>> workClock;
  // Flags given that only shape built-in scenes (a scene file sets these itself): loading a
  // scene file with any of them is a usage error, not a run that silently ignores them.
  std::vector<std::string> builtInOnly;
};

// Consumes `flag` and its value into `options` or `conditions` when it is a scene flag; false
// otherwise.
bool parseSceneFlag(const std::string& flag, ArgumentList& arguments,
                    samples::SceneOptions& options, RunConditions& conditions);

// --work-clock A:I: ms per attempt and per CG iteration, each 0 to 1000, not both 0.
std::pair<double, double> parseWorkClock(const std::string& flag, ArgumentList& arguments);

// The help text of those flags.
extern const char* const kSceneFlagsHelp;

}  // namespace largesteps::tools
