#pragma once
// What a command's SCENE argument names: a built-in scene by name.

#include <string>

#include "arguments.h"
#include "largesteps/engine/scene.h"
#include "scenes/built_in_scenes.h"

namespace largesteps::tools {

// A UsageError listing the built-in scenes when `scene` names none.
void checkSceneExists(const std::string& scene, const ArgumentList& arguments);
// The name to use for output folders: the scene's name, or the file name without extension.
std::string sceneStem(const std::string& scene);
engine::Scene loadScene(const std::string& scene, const samples::SceneOptions& options);

}  // namespace largesteps::tools
