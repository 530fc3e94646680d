#pragma once
// A scene: what to simulate (a Bullet world of rigid bodies and a frame loop with its cloth
// components) and for how long. Later issues add the camera and the scene file it came from.

#include <memory>
#include <string>

#include "largesteps/engine/frame_loop.h"
#include "largesteps/engine/physics_world.h"

namespace largesteps::engine {

struct Scene {
  std::string name;
  int frames = 120;
  // Declared before the loop so that it outlives the cloths that borrow its obstacles.
  std::unique_ptr<PhysicsWorld> world;  // null: no rigid bodies
  std::unique_ptr<FrameLoop> loop;
};

}  // namespace largesteps::engine
