#pragma once
// Flags shared by every command that builds a scene.

#include <string>

#include "arguments.h"
#include "scenes/built_in_scenes.h"

namespace largesteps::tools {

// Consumes `flag` and its value into `options` when it is a scene flag; false otherwise.
bool parseSceneFlag(const std::string& flag, ArgumentList& arguments, samples::SceneOptions& options);

// The help text of those flags.
extern const char* const kSceneFlagsHelp;

}  // namespace largesteps::tools
