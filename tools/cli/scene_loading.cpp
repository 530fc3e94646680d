#include "scene_loading.h"

#include <filesystem>

#include "largesteps/engine/scene_builder.h"
#include "largesteps/engine/scene_file.h"

namespace largesteps::tools {

bool isSceneFile(const std::string& scene) {
  return std::filesystem::path(scene).extension() == ".json";
}

void checkSceneExists(const std::string& scene, const ArgumentList& arguments) {
  if (isSceneFile(scene) || samples::findBuiltInScene(scene) != nullptr) return;
  std::string names;
  for (const auto& builtIn : samples::builtInScenes()) names += " " + builtIn.name;
  arguments.fail("unknown scene '" + scene + "'; built-in scenes:" + names +
                 "; or a scene file (.json)");
}

std::string sceneStem(const std::string& scene) {
  return std::filesystem::path(scene).stem().string();
}

LoadedScene loadScene(const std::string& scene, const samples::SceneOptions& options) {
  LoadedScene loaded;
  if (isSceneFile(scene)) {
    loaded.look = engine::loadSceneFile(scene);
    if (options.frames > 0) loaded.look.frames = options.frames;
    if (options.framesPerSecond > 0.0) loaded.look.framesPerSecond = options.framesPerSecond;
    loaded.scene = engine::buildScene(loaded.look);
    loaded.fromFile = true;
    return loaded;
  }
  const samples::BuiltInScene& builtIn = *samples::findBuiltInScene(scene);
  loaded.scene = builtIn.build(options);
  loaded.look.name = builtIn.name;
  loaded.look.camera = builtIn.camera;
  return loaded;
}

}  // namespace largesteps::tools
