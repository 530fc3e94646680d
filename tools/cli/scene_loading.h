#pragma once
// What a command's SCENE argument names: a built-in scene by name, or a scene file (a path
// ending in .json, docs/scene_format.md). Either way the command gets the built scene and its
// look: the camera, the image size and the colours the renderer needs.

#include <memory>
#include <string>

#include "arguments.h"
#include "largesteps/cloth/frame_budget.h"
#include "largesteps/engine/scene.h"
#include "largesteps/engine/scene_description.h"
#include "scene_options.h"
#include "scenes/built_in_scenes.h"

namespace largesteps::tools {

struct LoadedScene {
  engine::Scene scene;
  // A scene file's whole description; for a built-in scene its camera, with the default image
  // size and colours (cloths and bodies empty: every one gets the default colours).
  engine::SceneDescription look;
  bool fromFile = false;
  // The clock every cloth's budget reads, when the run conditions asked for --work-clock.
  std::unique_ptr<cloth::WorkClock> clock;
};

bool isSceneFile(const std::string& scene);
// A UsageError listing the built-in scenes when `scene` is neither one of them nor a .json path.
// (A scene file's own problems are found when it is loaded: engine::SceneFileError.)
void checkSceneExists(const std::string& scene, const ArgumentList& arguments);
// The name to use for output folders: the scene's name, or the file name without extension.
std::string sceneStem(const std::string& scene);
// Builds the scene. For a scene file, options.frames and options.framesPerSecond (when set)
// override the file's, and so do the run conditions (for every cloth); the file's own settings
// stand for everything else. Throws engine::SceneFileError for a bad file.
LoadedScene loadScene(const std::string& scene, const samples::SceneOptions& options,
                      const RunConditions& conditions = {});

}  // namespace largesteps::tools
