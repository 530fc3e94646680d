#pragma once
// The built-in scenes, built by the same functions for the command-line program, the tests and
// the benchmarks (so what a test checks is what a user runs).

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "largesteps/cloth/cloth.h"
#include "largesteps/engine/scene.h"
#include "largesteps/engine/scene_description.h"

namespace largesteps::samples {

struct SceneOptions {
  int resolution = 32;          // particles along each side of a sheet
  double framesPerSecond = 0.0;  // 0: the scene's own rate
  int frames = 0;               // 0: the scene's own length
  double stiffnessScale = 1.0;  // multiplies the stretch stiffness (and so its damping)
  // Contact scenes (contact_scenes.h).
  int selfContact = -1;         // -1: the scene's choice, 0: off, 1: on
  double slopeDegrees = 20.0;   // slope: the tilt of the box, degrees
  double friction = -1.0;       // < 0: the scene's friction coefficient
  bool coupled = true;          // hammock: whether the cloth pushes the dynamic box
  double boxMass = 1.0;         // hammock: the box's mass, kg
  bool ball = false;            // hammock: a ball of 0.1 m radius and the box's mass instead
  double rodRadius = 0.005;     // drape-rod: the rod's radius, m
  double plateHalfWidth = 0.25;  // drape-plate: half the plate's width across x, m
  double dropHeight = -1.0;     // drape scenes: < 0: the scene's height to drop the sheet from, m
  double barSpeed = 3.0;        // bar: m/s through the sheet
  double barSpin = 0.0;         // bar: rad/s about the direction it moves in
  cloth::ClothSettings cloth;   // everything else about the cloth, defaults as documented
};

// A 1 m x 1 m sheet, held horizontal at 1.5 m, clipped at its two corners on the v = 0 edge
// (every particle within 3 cm of the corner pinned) so
// it swings down and hangs. 30 frames per second (the paper's rate), 120 frames.
engine::Scene buildHangingSheet(const SceneOptions& options);

// The same sheet, unpinned, falling freely: no obstacles, no air drag.
engine::Scene buildFreeFall(const SceneOptions& options);

struct BuiltInScene {
  std::string name;
  std::string description;
  std::function<engine::Scene(const SceneOptions&)> build;
  // Where `largesteps run` looks from when it renders the scene.
  engine::CameraDescription camera;
};

const std::vector<BuiltInScene>& builtInScenes();
const BuiltInScene* findBuiltInScene(std::string_view name);

}  // namespace largesteps::samples
