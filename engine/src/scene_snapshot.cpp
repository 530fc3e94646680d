// Snapshots of a scene (scene_snapshot.h): taking one, checking it against a scene and putting
// it in, and reading and writing its file (the format is snapshot_file.cpp's).

#include "largesteps/engine/scene_snapshot.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "contact_manifolds.h"

namespace largesteps::engine {
namespace {

void fromTransform(const btTransform& transform, std::array<double, 12>& values) {
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column)
      values[static_cast<std::size_t>(3 * row + column)] = transform.getBasis()[row][column];
  }
  for (int axis = 0; axis < 3; ++axis)
    values[static_cast<std::size_t>(9 + axis)] = transform.getOrigin()[axis];
}

// Every value came from a float, so the narrowing is exact.
btTransform toTransform(const std::array<double, 12>& v) {
  const auto f = [&v](std::size_t k) { return static_cast<btScalar>(v[k]); };
  return btTransform(btMatrix3x3(f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8)),
                     btVector3(f(9), f(10), f(11)));
}

std::array<double, 3> fromVector(const btVector3& vector) {
  return {vector.x(), vector.y(), vector.z()};
}

btVector3 toVector(const std::array<double, 3>& v) {
  return btVector3(static_cast<btScalar>(v[0]), static_cast<btScalar>(v[1]),
                   static_cast<btScalar>(v[2]));
}

BodySnapshot bodySnapshot(const PhysicsWorld& world, int index) {
  const btRigidBody& rigid = world.body(index);
  BodySnapshot body;
  body.name = world.name(index);
  body.motion = world.motion(index);
  fromTransform(rigid.getWorldTransform(), body.transform);
  fromTransform(rigid.getInterpolationWorldTransform(), body.interpolationTransform);
  body.linearVelocity = fromVector(rigid.getLinearVelocity());
  body.angularVelocity = fromVector(rigid.getAngularVelocity());
  body.interpolationLinearVelocity = fromVector(rigid.getInterpolationLinearVelocity());
  body.interpolationAngularVelocity = fromVector(rigid.getInterpolationAngularVelocity());
  body.activationState = rigid.getActivationState();
  body.deactivationTime = rigid.getDeactivationTime();
  body.hitFraction = rigid.getHitFraction();
  return body;
}

void restoreBody(PhysicsWorld& world, int index, const BodySnapshot& body) {
  btRigidBody& rigid = world.body(index);
  rigid.setWorldTransform(toTransform(body.transform));
  rigid.setInterpolationWorldTransform(toTransform(body.interpolationTransform));
  rigid.setLinearVelocity(toVector(body.linearVelocity));
  rigid.setAngularVelocity(toVector(body.angularVelocity));
  rigid.setInterpolationLinearVelocity(toVector(body.interpolationLinearVelocity));
  rigid.setInterpolationAngularVelocity(toVector(body.interpolationAngularVelocity));
  // Bullet last computed it from this orientation, at the end of the body's last step.
  rigid.updateInertiaTensor();
  rigid.forceActivationState(body.activationState);
  rigid.setDeactivationTime(static_cast<btScalar>(body.deactivationTime));
  rigid.setHitFraction(static_cast<btScalar>(body.hitFraction));
  rigid.clearForces();
  world.dynamicsWorld().updateSingleAabb(&rigid);
}

const char* motionName(Motion motion) {
  switch (motion) {
    case Motion::Static:
      return "static";
    case Motion::Kinematic:
      return "kinematic";
    case Motion::Dynamic:
      return "dynamic";
  }
  return "?";
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

template <class T>
bool allFinite(const T& values) {
  for (const double value : values) {
    if (!std::isfinite(value))
      return false;
  }
  return true;
}

// Empty when the snapshot fits the scene, else what does not.
std::string mismatch(const Scene& scene, const SceneSnapshot& snapshot) {
  if (snapshot.sceneName != scene.name)
    return "it is of scene '" + snapshot.sceneName + "', this is '" + scene.name + "'";
  if (scene.loop == nullptr)
    return "the scene has no frame loop";
  const FrameLoop& loop = *scene.loop;
  if (snapshot.framePeriod != loop.framePeriod())
    return "its frame period is " + number(snapshot.framePeriod) + " s, the scene's " +
           number(loop.framePeriod()) + " s";
  if (snapshot.frame < 0)
    return "its frame count is negative";
  const PhysicsWorld* world = scene.world.get();
  if (snapshot.hasWorld != (world != nullptr))
    return snapshot.hasWorld ? "it has rigid bodies, the scene has no world"
                             : "it has no world, the scene has rigid bodies";
  if (world != nullptr) {
    if (world->inFrame())
      return "the scene's world is inside a frame";
    if (!std::isfinite(snapshot.worldTime))
      return "its world time is not finite";
    if (static_cast<int>(snapshot.bodies.size()) != world->bodyCount())
      return "it has " + std::to_string(snapshot.bodies.size()) + " bodies, the scene " +
             std::to_string(world->bodyCount());
    for (int i = 0; i < world->bodyCount(); ++i) {
      const BodySnapshot& body = snapshot.bodies[static_cast<std::size_t>(i)];
      if (body.name != world->name(i) || body.motion != world->motion(i))
        return "body " + std::to_string(i) + " is the " + motionName(body.motion) + " '" +
               body.name + "', the scene's the " + motionName(world->motion(i)) + " '" +
               world->name(i) + "'";
      if (!allFinite(body.transform) || !allFinite(body.interpolationTransform) ||
          !allFinite(body.linearVelocity) || !allFinite(body.angularVelocity) ||
          !allFinite(body.interpolationLinearVelocity) ||
          !allFinite(body.interpolationAngularVelocity) || !std::isfinite(body.deactivationTime) ||
          !std::isfinite(body.hitFraction))
        return "body '" + body.name + "' has a non-finite pose or velocity";
      if (body.activationState < ACTIVE_TAG || body.activationState > DISABLE_SIMULATION)
        return "body '" + body.name + "' has an activation state Bullet does not know";
    }
    if (std::string problem = detail::manifoldProblem(*world, snapshot.manifolds); !problem.empty())
      return problem;
  } else if (!snapshot.manifolds.empty()) {
    return "it has contact manifolds but no world";
  }
  const auto& components = loop.components();
  if (snapshot.components.size() != components.size())
    return "it has " + std::to_string(snapshot.components.size()) + " cloths, the scene " +
           std::to_string(components.size());
  for (std::size_t k = 0; k < components.size(); ++k) {
    const ClothComponentSnapshot& saved = snapshot.components[k];
    const ClothComponent& component = *components[k];
    const cloth::ClothAsset& asset = component.cloth().asset();
    const std::string label = "cloth '" + saved.name + "'";
    if (saved.name != component.name())
      return "cloth " + std::to_string(k) + " is '" + saved.name + "', the scene's '" +
             component.name() + "'";
    if (saved.particleCount != asset.particleCount())
      return label + " has " + std::to_string(saved.particleCount) + " particles, the scene's " +
             std::to_string(asset.particleCount());
    if (saved.triangleCount != static_cast<std::int64_t>(asset.triangles().size()))
      return label + " has " + std::to_string(saved.triangleCount) + " triangles, the scene's " +
             std::to_string(asset.triangles().size());
    if (saved.framesOverBudget < 0)
      return label + " has a negative count of frames over budget";
    if (std::string problem = cloth::checkSnapshot(saved.cloth, asset.particleCount(),
                                                   component.cloth().constraints());
        !problem.empty())
      return label + ": " + problem;
  }
  return {};
}

}  // namespace

SceneSnapshot takeSnapshot(const Scene& scene) {
  if (scene.loop == nullptr)
    throw std::logic_error("snapshot: the scene has no frame loop");
  SceneSnapshot snapshot;
  snapshot.sceneName = scene.name;
  snapshot.frame = scene.loop->frame();
  snapshot.framePeriod = scene.loop->framePeriod();
  if (const PhysicsWorld* world = scene.world.get()) {
    if (world->inFrame())
      throw std::logic_error("snapshot: taken inside a frame");
    snapshot.hasWorld = true;
    snapshot.worldTime = world->time();
    for (int i = 0; i < world->bodyCount(); ++i)
      snapshot.bodies.push_back(bodySnapshot(*world, i));
    // Reading the dispatcher needs the world without const; nothing is changed.
    snapshot.manifolds = detail::takeManifolds(*scene.world);
  }
  for (const auto& component : scene.loop->components()) {
    ClothComponentSnapshot saved;
    saved.name = component->name();
    saved.particleCount = component->cloth().asset().particleCount();
    saved.triangleCount = static_cast<std::int64_t>(component->cloth().asset().triangles().size());
    saved.framesOverBudget = component->framesOverBudget();
    saved.lastFrameOverBudget = component->lastFrameOverBudget();
    saved.cloth = component->cloth().snapshot();
    snapshot.components.push_back(std::move(saved));
  }
  return snapshot;
}

void restoreSnapshot(Scene& scene, const SceneSnapshot& snapshot) {
  if (std::string problem = mismatch(scene, snapshot); !problem.empty())
    throw SnapshotError("the snapshot does not fit the scene: " + problem);
  // Everything is checked: from here on only a broken assumption about Bullet's internals
  // (contact_manifolds.h, std::logic_error) or a scene's own path would throw.
  scene.loop->resumeAt(snapshot.frame);
  if (PhysicsWorld* world = scene.world.get()) {
    world->resumeAt(snapshot.worldTime);
    for (int i = 0; i < world->bodyCount(); ++i) {
      if (world->motion(i) == Motion::Dynamic)
        restoreBody(*world, i, snapshot.bodies[static_cast<std::size_t>(i)]);
    }
    detail::restoreManifolds(*world, snapshot.manifolds);
  }
  const auto& components = scene.loop->components();
  for (std::size_t k = 0; k < components.size(); ++k) {
    const ClothComponentSnapshot& saved = snapshot.components[k];
    components[k]->cloth().restore(saved.cloth);
    components[k]->restoreBudgetCounts(saved.framesOverBudget, saved.lastFrameOverBudget);
  }
}

void saveSnapshot(const Scene& scene, const std::filesystem::path& path) {
  const std::vector<char> bytes = encodeSnapshot(takeSnapshot(scene));
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.close();
  if (!file)
    throw SnapshotError("snapshot " + path.string() + ": cannot write the file");
}

void loadSnapshot(Scene& scene, const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file)
    throw SnapshotError("snapshot " + path.string() + ": cannot open the file");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(file)),
                                std::istreambuf_iterator<char>());
  if (file.bad())
    throw SnapshotError("snapshot " + path.string() + ": cannot read the file");
  const SceneSnapshot snapshot = decodeSnapshot(bytes, path.string());
  try {
    restoreSnapshot(scene, snapshot);
  } catch (const SnapshotError& error) {
    throw SnapshotError("snapshot " + path.string() + ": " + error.what());
  }
}

}  // namespace largesteps::engine
