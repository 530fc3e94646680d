#include "scene_loading.h"

#include <filesystem>

namespace largesteps::tools {

void checkSceneExists(const std::string& scene, const ArgumentList& arguments) {
  if (samples::findBuiltInScene(scene) != nullptr) return;
  std::string names;
  for (const auto& builtIn : samples::builtInScenes()) names += " " + builtIn.name;
  arguments.fail("unknown scene '" + scene + "'; built-in scenes:" + names);
}

std::string sceneStem(const std::string& scene) {
  return std::filesystem::path(scene).stem().string();
}

engine::Scene loadScene(const std::string& scene, const samples::SceneOptions& options) {
  return samples::findBuiltInScene(scene)->build(options);
}

}  // namespace largesteps::tools
