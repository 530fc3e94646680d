#include "largesteps/engine/scene_builder.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "largesteps/cloth_fcl/fcl_triangle_hierarchy.h"
#include "scene_resolution.h"

namespace largesteps::engine {
namespace {

using cloth::Vector3;

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// x_world = outer * (inner * x).
Pose compose(const Pose& outer, const Pose& inner) {
  return Pose{outer.toWorld(inner.position), (outer.orientation * inner.orientation).normalized()};
}

// The swing of OscillationDescription (scene_description.h), about a pivot in the parent's
// frame.
Path oscillation(const OscillationDescription& swing, const Pose& rest) {
  const Vector3 axis = swing.axis.normalized();
  return [swing, rest, axis](double time) {
    const double tau = std::clamp(time, swing.start, swing.stop);
    const double angle =
        swing.amplitudeDegrees * kRadiansPerDegree *
        std::sin(2.0 * std::numbers::pi * (tau - swing.start) / swing.period +
                 swing.phaseDegrees * kRadiansPerDegree);
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle, axis));
    return Pose{swing.pivot + turn * (rest.position - swing.pivot),
                (turn * rest.orientation).normalized()};
  };
}

// The body's own motion in its parent's frame, or nothing when it does not move by itself.
std::optional<Path> ownPath(const RigidBodyDescription& body, const std::string& path) {
  switch (body.motion.kind) {
    case MotionKind::Keyframed: {
      if (body.motion.keys.empty()) {
        throw SceneDescriptionError(path + ".motion.keys", "at least one key", "none");
      }
      std::vector<Keyframe> keys;
      for (const KeyDescription& key : body.motion.keys)
        keys.push_back(Keyframe{key.time, key.pose.pose()});
      return keyframedPath(std::move(keys));
    }
    case MotionKind::Oscillate:
      if (!(body.motion.oscillation.period > 0.0)) {
        throw SceneDescriptionError(path + ".motion.period", "a number > 0 (s)",
                                    std::to_string(body.motion.oscillation.period));
      }
      return oscillation(body.motion.oscillation, body.pose.pose());
    case MotionKind::Static:
    case MotionKind::Dynamic:
      break;
  }
  return std::nullopt;
}

ShapeDescription shapeOf(const BodyShapeDescription& shape) {
  switch (shape.kind) {
    case ShapeKind::Plane: return ShapeDescription::plane(shape.normal, shape.offset);
    case ShapeKind::Box: return ShapeDescription::box(0.5 * shape.size);
    case ShapeKind::Sphere: return ShapeDescription::sphere(shape.radius);
    case ShapeKind::Capsule: return ShapeDescription::capsule(shape.radius, 0.5 * shape.length);
    case ShapeKind::TriangleMesh: return bodyShapeFromObj(shape.obj, shape.scale);
  }
  return {};
}

// Where each body is: a path for the kinematic ones (their own or their parent's), a pose for
// the others.
struct Placement {
  std::optional<Path> path;
  Pose pose;
};

Placement place(const SceneDescription& scene, const std::vector<Placement>& earlier, int index) {
  const RigidBodyDescription& body = scene.bodies[index];
  const std::string path = "bodies[" + std::to_string(index) + "]";
  Placement own{ownPath(body, path), body.pose.pose()};
  if (body.parent.empty()) return own;
  // checkNames has made sure the parent is listed earlier and neither body is dynamic.
  const auto parent = std::find_if(scene.bodies.begin(), scene.bodies.begin() + index,
                                   [&](const auto& b) { return b.name == body.parent; });
  const Placement& outer = earlier[static_cast<std::size_t>(parent - scene.bodies.begin())];
  if (!outer.path && !own.path) return Placement{std::nullopt, compose(outer.pose, own.pose)};
  const Path outerPath = outer.path ? *outer.path : fixedPath(outer.pose);
  const Path innerPath = own.path ? *own.path : fixedPath(own.pose);
  return Placement{Path([outerPath, innerPath](double time) {
                     return compose(outerPath(time), innerPath(time));
                   }),
                   Pose{}};
}

BodyDescription bodyOf(const RigidBodyDescription& body, const Placement& placement) {
  BodyDescription result;
  if (placement.path) {
    result = BodyDescription::kinematicBody(body.name, shapeOf(body.shape), *placement.path);
  } else if (body.motion.kind == MotionKind::Dynamic) {
    result = BodyDescription::dynamicBody(body.name, shapeOf(body.shape), body.motion.mass,
                                          placement.pose);
    result.linearVelocity = body.motion.velocity;
    result.angularVelocity = kRadiansPerDegree * body.motion.angularVelocityDegrees;
  } else {
    result = BodyDescription::staticBody(body.name, shapeOf(body.shape), placement.pose);
  }
  result.friction = body.friction;
  result.thickness = body.thickness;
  result.coupled = body.coupled;
  return result;
}

cloth::ClothSettings settingsOf(const SceneDescription& scene, const ClothDescription& cloth) {
  cloth::ClothSettings settings;
  settings.material = cloth.material;
  settings.integrator = cloth.solver.integrator;
  settings.solver = cloth.solver.linearSolver;
  settings.stepper = cloth.solver.stepper;
  settings.gravity = scene.gravity;
  settings.threads = cloth.solver.threads;
  settings.budget.budgetMs = cloth.solver.budgetMs;
  settings.contact = cloth.contact;
  const WindDescription& wind = scene.wind;
  cloth::AirSettings& air = settings.air;
  air.enabled = wind.enabled;
  air.density = wind.density;
  air.dragCoefficient = wind.dragCoefficient;
  air.liftCoefficient = wind.liftCoefficient;
  air.windVelocity = wind.windVelocity;
  air.gustStrength = wind.gustStrength;
  air.gustPeriod = wind.gustPeriod;
  air.gustLength = wind.gustLength;
  air.turbulence = wind.turbulence;
  air.seed = wind.seed;
  return settings;
}

void addCloth(Scene& scene, const SceneDescription& description, int index) {
  const ClothDescription& cloth = description.cloths[index];
  const std::string path = "cloths[" + std::to_string(index) + "]";
  const cloth::TriangleMesh mesh = describedClothMesh(cloth, path);
  const ClothHolds holds = resolveHolds(cloth, mesh, description.bodies, path);
  const cloth::ClothSettings settings = settingsOf(description, cloth);
  auto asset = cloth::ClothAsset::fromMesh(mesh);
  auto simulated = std::make_unique<cloth::Cloth>(asset, settings);
  if (scene.world != nullptr) simulated->setObstacles(&scene.world->obstacles());
  if (settings.contact.selfContact)
    simulated->setTriangleHierarchy(std::make_unique<fcl_backend::FclTriangleHierarchy>(*asset));
  for (const cloth::Index p : holds.pins) simulated->pin(p);
  ClothComponent& component = scene.loop->add(
      std::make_unique<ClothComponent>(cloth.name, std::move(simulated)));
  for (const ClothHolds::Attachment& attachment : holds.attachments) {
    for (const cloth::Index p : attachment.particles)
      component.attachments().attach(component.cloth(), p, attachment.body, *scene.world);
  }
}

}  // namespace

SceneDescriptionError::SceneDescriptionError(std::string keyPath, std::string expected,
                                             std::string got)
    : std::invalid_argument(keyPath + ": expected " + expected + ", got " + got),
      keyPath_(std::move(keyPath)),
      expected_(std::move(expected)),
      got_(std::move(got)) {}

Scene buildScene(const SceneDescription& description) {
  if (!(std::isfinite(description.framesPerSecond) && description.framesPerSecond > 0.0)) {
    throw SceneDescriptionError("framesPerSecond", "a number > 0",
                                std::to_string(description.framesPerSecond));
  }
  checkNames(description);
  Scene scene;
  scene.name = description.name;
  scene.frames = description.frames;
  if (!description.bodies.empty()) {
    scene.world = std::make_unique<PhysicsWorld>(description.gravity);
    std::vector<Placement> placements;
    for (int k = 0; k < static_cast<int>(description.bodies.size()); ++k) {
      placements.push_back(place(description, placements, k));
      scene.world->addBody(bodyOf(description.bodies[k], placements.back()));
    }
  }
  scene.loop = std::make_unique<FrameLoop>(1.0 / description.framesPerSecond);
  scene.loop->setWorld(scene.world.get());
  for (int k = 0; k < static_cast<int>(description.cloths.size()); ++k)
    addCloth(scene, description, k);
  return scene;
}

}  // namespace largesteps::engine
