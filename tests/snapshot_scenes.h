#pragma once
// Scenes of the snapshot tests that no built-in scene covers: dynamic Bullet bodies touching each
// other and the ground under a cloth.

#include <memory>

#include "largesteps/engine/scene.h"

namespace largesteps::testing {

// The engine's world with dynamic bodies in Bullet contact, which no built-in scene has: a 2 kg
// box resting on the ground, a sheet falling over it. Bullet keeps the box's contact points with
// the ground from step to step (its warm start).
inline engine::Scene buildBoxOnGround() {
  using cloth::Vector3;
  engine::Scene scene;
  scene.name = "box-on-ground";
  scene.world = std::make_unique<engine::PhysicsWorld>();
  scene.loop = std::make_unique<engine::FrameLoop>(1.0 / 30.0);
  scene.loop->setWorld(scene.world.get());
  scene.world->addBody(engine::BodyDescription::staticGround("ground"));
  scene.world->addBody(engine::BodyDescription::dynamicBox(
      "box", Vector3::Constant(0.15), 2.0, engine::Pose::at(Vector3(0.0, 0.16, 0.0))));
  // u along x, v along z: flat, 0.3 m above the box.
  const cloth::TriangleMesh mesh =
      cloth::makeGridSheet(12, 0.8, 0.8, Vector3(-0.4, 0.45, -0.4), Vector3::UnitZ());
  cloth::ClothSettings settings;
  settings.threads = 1;
  auto sheet = std::make_unique<cloth::Cloth>(cloth::ClothAsset::fromMesh(mesh), settings);
  sheet->setObstacles(&scene.world->obstacles());
  scene.loop->add(std::make_unique<engine::ClothComponent>("sheet", std::move(sheet)));
  return scene;
}

// The same with three more dynamic bodies: a small box on the big one, a ball rolling into it and
// a spinning capsule on the ground, so that Bullet's pairs form and part after the snapshot.
inline engine::Scene buildStack() {
  using cloth::Vector3;
  engine::Scene scene = buildBoxOnGround();
  scene.name = "stack";
  scene.world->addBody(engine::BodyDescription::dynamicBox(
      "top", Vector3(0.08, 0.05, 0.08), 0.5, engine::Pose::at(Vector3(0.05, 0.36, 0.02))));
  engine::BodyDescription ball =
      engine::BodyDescription::dynamicBody("ball", engine::ShapeDescription::sphere(0.06), 0.3,
                                           engine::Pose::at(Vector3(0.3, 0.5, 0.1)));
  ball.linearVelocity = Vector3(-1.0, 0.0, 0.0);
  scene.world->addBody(ball);
  engine::BodyDescription capsule =
      engine::BodyDescription::dynamicBody("capsule", engine::ShapeDescription::capsule(0.04, 0.1),
                                           0.4, engine::Pose::at(Vector3(-0.35, 0.1, -0.2)));
  capsule.angularVelocity = Vector3(0.0, 0.0, 3.0);
  scene.world->addBody(capsule);
  return scene;
}

}  // namespace largesteps::testing
