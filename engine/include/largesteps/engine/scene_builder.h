#pragma once
// A SceneDescription (scene_description.h) made into an engine::Scene: the Bullet world of its
// bodies (none when it has no bodies), the frame loop at its rate, and one cloth component per
// cloth, colliding with every body, pinned and attached as described, with an FCL hierarchy
// when its self-contact is on.
//
// Body k of scene.world is description.bodies[k] and component k of scene.loop is
// description.cloths[k], so a renderer or a camera finds a body's colour and a cloth's colours
// in the description by index (or PhysicsWorld::findBody by name).

#include <stdexcept>
#include <string>

#include "largesteps/engine/scene.h"
#include "largesteps/engine/scene_description.h"

namespace largesteps::engine {

// A description that cannot be built, named by its key path as in a scene file
// (cloths[0].pins[2]); what() reads "KEY.PATH: expected WHAT, got WHAT". loadSceneFile
// reports the same problems as SceneFileError before a description reaches the builder.
class SceneDescriptionError : public std::invalid_argument {
 public:
  SceneDescriptionError(std::string keyPath, std::string expected, std::string got);

  const std::string& keyPath() const { return keyPath_; }
  const std::string& expected() const { return expected_; }
  const std::string& got() const { return got_; }

 private:
  std::string keyPath_, expected_, got_;
};

// Throws SceneDescriptionError (and, for values loadSceneFile would have refused, the
// std::invalid_argument of the engine part that refuses them).
Scene buildScene(const SceneDescription& description);

}  // namespace largesteps::engine
