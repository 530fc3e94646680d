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

namespace {

void applyConditions(const RunConditions& conditions, double& budgetMs, int& threads,
                     cloth::ClothMaterial& material) {
  if (conditions.budgetMs) budgetMs = *conditions.budgetMs;
  if (conditions.threads) threads = *conditions.threads;
  if (conditions.maxStretch) material.maxStretch = *conditions.maxStretch;
  if (conditions.maxCompression) material.maxCompression = *conditions.maxCompression;
}

}  // namespace

LoadedScene loadScene(const std::string& scene, const samples::SceneOptions& options,
                      const RunConditions& conditions) {
  LoadedScene loaded;
  if (isSceneFile(scene)) {
    if (!conditions.builtInOnly.empty()) {
      std::string flags;
      for (const std::string& flag : conditions.builtInOnly)
        flags += (flags.empty() ? "" : ", ") + flag;
      throw UsageError("largesteps: not for a scene file: " + flags +
                       " (these shape built-in scenes; " + scene +
                       " sets them itself: its \"solver\", \"material\", \"contact\" and "
                       "\"mesh\" keys, docs/scene_format.md)");
    }
    loaded.look = engine::loadSceneFile(scene);
    if (options.frames > 0) loaded.look.frames = options.frames;
    if (options.framesPerSecond > 0.0) loaded.look.framesPerSecond = options.framesPerSecond;
    for (engine::ClothDescription& cloth : loaded.look.cloths)
      applyConditions(conditions, cloth.solver.budgetMs, cloth.solver.threads, cloth.material);
    loaded.scene = engine::buildScene(loaded.look);
    loaded.fromFile = true;
  } else {
    const samples::BuiltInScene& builtIn = *samples::findBuiltInScene(scene);
    samples::SceneOptions built = options;
    applyConditions(conditions, built.cloth.budget.budgetMs, built.cloth.threads,
                    built.cloth.material);
    loaded.scene = builtIn.build(built);
    loaded.look.name = builtIn.name;
    loaded.look.camera = builtIn.camera;
  }
  for (const auto& [frame, seconds] : conditions.hitches)
    loaded.scene.loop->setHitch(frame, seconds);
  if (conditions.workClock) {
    loaded.clock = std::make_unique<cloth::WorkClock>(conditions.workClock->first,
                                                      conditions.workClock->second);
    for (const auto& component : loaded.scene.loop->components())
      component->cloth().setBudgetClock(loaded.clock.get());
  }
  return loaded;
}

}  // namespace largesteps::tools
