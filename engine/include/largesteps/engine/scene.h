#pragma once
// A scene: what to simulate (a frame loop with its cloth components) and for how long.
// Later issues add the Bullet world, the camera and the scene file it came from.

#include <memory>
#include <string>

#include "largesteps/engine/frame_loop.h"

namespace largesteps::engine {

struct Scene {
  std::string name;
  int frames = 120;
  std::unique_ptr<FrameLoop> loop;
};

}  // namespace largesteps::engine
