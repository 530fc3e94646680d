#include "scenes/built_in_scenes.h"

#include "scenes/contact_scenes.h"

#include <memory>

namespace largesteps::samples {
namespace {

constexpr double kSheetSize = 1.0;     // m
constexpr double kSheetHeight = 1.5;   // m above the origin
constexpr double kPaperFrameRate = 30.0;  // frames per second
constexpr int kDefaultFrames = 120;
// The hanging sheet is held by two clips of this radius at its v = 0 corners (m). A clip of a
// fixed size, rather than one pinned particle, keeps the corner stress, and so the largest
// strain, independent of the resolution: one particle carrying half the weight at 128x128 had
// 2% strain against 0.5% at 32x32. Below 64x64 a clip holds only the corner particle.
constexpr double kClipRadius = 0.03;

engine::Scene sheetScene(const std::string& name, const SceneOptions& options, bool pinned) {
  const cloth::TriangleMesh mesh = cloth::makeGridSheet(
      options.resolution, kSheetSize, kSheetSize,
      cloth::Vector3(-0.5 * kSheetSize, kSheetHeight, 0.0), cloth::Vector3::UnitZ());
  cloth::ClothSettings settings = options.cloth;
  settings.material.stretchStiffness *= options.stiffnessScale;
  auto sheet = std::make_unique<cloth::Cloth>(cloth::ClothAsset::fromMesh(mesh), settings);
  if (pinned) {
    const cloth::Vector3 corners[2] = {mesh.positions[0],                           // (u, v) = (0, 0)
                                       mesh.positions[options.resolution - 1]};     // (u, v) = (1, 0)
    for (cloth::Index i = 0; i < static_cast<cloth::Index>(mesh.positions.size()); ++i) {
      for (const cloth::Vector3& corner : corners) {
        if ((mesh.positions[i] - corner).norm() <= kClipRadius) {
          sheet->pin(i);
          break;
        }
      }
    }
  }
  engine::Scene scene;
  scene.name = name;
  scene.frames = options.frames > 0 ? options.frames : kDefaultFrames;
  const double rate = options.framesPerSecond > 0.0 ? options.framesPerSecond : kPaperFrameRate;
  scene.loop = std::make_unique<engine::FrameLoop>(1.0 / rate);
  scene.loop->add(std::make_unique<engine::ClothComponent>("sheet", std::move(sheet)));
  return scene;
}

}  // namespace

engine::Scene buildHangingSheet(const SceneOptions& options) {
  return sheetScene("hanging-sheet", options, true);
}

engine::Scene buildFreeFall(const SceneOptions& options) {
  return sheetScene("free-fall", options, false);
}

const std::vector<BuiltInScene>& builtInScenes() {
  using cloth::Vector3;
  // Cameras: a three-quarter view from the front, looking at the middle of the action.
  const auto camera = [](Vector3 position, Vector3 target) {
    engine::CameraDescription description;
    description.position = position;
    description.target = target;
    return description;
  };
  const engine::CameraDescription sheet = camera(Vector3(1.5, 1.9, 2.1), Vector3(0.0, 1.05, 0.3));
  const engine::CameraDescription drape = camera(Vector3(1.3, 1.5, 2.2), Vector3(0.0, 0.4, 0.0));
  const engine::CameraDescription floor = camera(Vector3(1.2, 1.4, 2.0), Vector3(0.0, 0.1, 0.0));
  static const std::vector<BuiltInScene> scenes = {
      {"hanging-sheet", "a 1 m sheet pinned at two corners swings down from horizontal",
       buildHangingSheet, sheet},
      {"free-fall", "the same sheet, unpinned, falling with no drag", buildFreeFall,
       camera(Vector3(2.0, 0.5, 4.5), Vector3(0.0, 0.0, 0.5))},
      {"drape-sphere", "a sheet dropped onto a sphere", buildDrapeSphere, drape},
      {"drape-box", "a sheet dropped onto a cube (sharp edges)", buildDrapeBox, drape},
      {"drape-capsule", "a sheet dropped onto a lying capsule", buildDrapeCapsule, drape},
      {"drape-rod", "a sheet dropped onto a lying rod thinner than its spacing", buildDrapeRod,
       drape},
      {"drape-plate", "a sheet dropped onto a plate 2 mm thick, face up", buildDrapePlate,
       drape},
      {"drape-blade", "a sheet dropped onto a plate 2 mm thick standing on its edge",
       buildDrapeBlade, drape},
      {"drape-corner", "a sheet dropped onto the corner of a cube standing on a corner",
       buildDrapeCorner, drape},
      {"bar", "a thin bar moved (--bar-speed) and turned (--bar-spin) through a hanging sheet",
       buildBar, camera(Vector3(2.4, 1.4, 1.6), Vector3(0.0, 0.9, 0.0))},
      {"fold", "a sheet pleated in three layers falls and folds onto itself (self-contact)",
       buildFold, floor},
      {"two-sheets", "two sheets fall onto the ground and each other (self-contact)",
       buildTwoSheets, floor},
      {"sweep", "a kinematic box crosses a hanging sheet at 5 m/s", buildSweep,
       camera(Vector3(2.4, 1.4, 1.6), Vector3(0.0, 0.9, 0.0))},
      {"slope", "a small sheet on a tilted box (--slope degrees, --friction)", buildSlope,
       camera(Vector3(0.9, 1.3, 1.2), Vector3(0.0, 0.3, 0.0))},
      {"hammock", "a dynamic box dropped into a sheet pinned at its corners", buildHammock,
       camera(Vector3(1.5, 1.6, 2.2), Vector3(0.0, 0.7, 0.0))},
  };
  return scenes;
}

const BuiltInScene* findBuiltInScene(std::string_view name) {
  for (const BuiltInScene& scene : builtInScenes()) {
    if (scene.name == name) return &scene;
  }
  return nullptr;
}

}  // namespace largesteps::samples
