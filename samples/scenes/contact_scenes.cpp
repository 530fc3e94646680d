#include "scenes/contact_scenes.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "largesteps/cloth_fcl/fcl_triangle_hierarchy.h"

namespace largesteps::samples {
namespace {

using cloth::Vector3;
using engine::BodyDescription;
using engine::Pose;
using engine::ShapeDescription;

constexpr double kFrameRate = 30.0;  // frames per second, the paper's
constexpr double kSheetSize = 1.0;   // m
constexpr double kObstacleThickness = 0.01;  // m: cloth rests 1 cm out of a surface

double degrees(double angle) { return angle * std::numbers::pi / 180.0; }

Pose poseAt(const Vector3& position, double angle = 0.0, const Vector3& axis = Vector3::UnitY()) {
  Pose pose;
  pose.position = position;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
  return pose;
}

// A square sheet of `size` metres lying flat (normal +y) centred on `pose`'s position, turned
// by its orientation.
cloth::TriangleMesh flatSheet(int resolution, double size, const Pose& pose) {
  cloth::TriangleMesh mesh = cloth::makeGridSheet(
      resolution, size, size, Vector3(-0.5 * size, 0.0, -0.5 * size), Vector3::UnitZ());
  for (Vector3& x : mesh.positions) x = pose.toWorld(x);
  return mesh;
}

// Both meshes as one (the second's indices shifted): one cloth of two pieces.
cloth::TriangleMesh merged(const cloth::TriangleMesh& first, const cloth::TriangleMesh& second) {
  cloth::TriangleMesh mesh = first;
  const auto shift = static_cast<cloth::Index>(first.positions.size());
  mesh.positions.insert(mesh.positions.end(), second.positions.begin(), second.positions.end());
  for (auto triangle : second.triangles) {
    for (cloth::Index& corner : triangle) corner += shift;
    mesh.triangles.push_back(triangle);
  }
  mesh.restCoordinates.insert(mesh.restCoordinates.end(), second.restCoordinates.begin(),
                              second.restCoordinates.end());
  return mesh;
}

engine::Scene worldScene(const std::string& name, const SceneOptions& options, int frames) {
  engine::Scene scene;
  scene.name = name;
  scene.frames = options.frames > 0 ? options.frames : frames;
  const double rate = options.framesPerSecond > 0.0 ? options.framesPerSecond : kFrameRate;
  scene.world = std::make_unique<engine::PhysicsWorld>(options.cloth.gravity);
  scene.loop = std::make_unique<engine::FrameLoop>(1.0 / rate);
  scene.loop->setWorld(scene.world.get());
  return scene;
}

double frictionOr(const SceneOptions& options, double sceneDefault) {
  return options.friction >= 0.0 ? options.friction : sceneDefault;
}

void addGround(engine::Scene& scene, const SceneOptions& options) {
  BodyDescription ground = BodyDescription::staticGround("ground");
  ground.friction = frictionOr(options, 0.5);
  ground.thickness = kObstacleThickness;
  scene.world->addBody(ground);
}

int addBody(engine::Scene& scene, const SceneOptions& options, BodyDescription body) {
  body.friction = frictionOr(options, body.friction);
  return scene.world->addBody(body);
}

// The cloth of a scene: colliding with every body of its world, and with itself when
// self-contact is on (the scene's choice unless the options say).
engine::ClothComponent& addCloth(engine::Scene& scene, const SceneOptions& options,
                                 const cloth::TriangleMesh& mesh, bool selfContactByDefault) {
  cloth::ClothSettings settings = options.cloth;
  settings.material.stretchStiffness *= options.stiffnessScale;
  settings.contact.selfContact =
      options.selfContact < 0 ? selfContactByDefault : options.selfContact > 0;
  auto asset = cloth::ClothAsset::fromMesh(mesh);
  auto sheet = std::make_unique<cloth::Cloth>(asset, settings);
  sheet->setObstacles(&scene.world->obstacles());
  if (settings.contact.selfContact)
    sheet->setTriangleHierarchy(std::make_unique<fcl_backend::FclTriangleHierarchy>(*asset));
  return scene.loop->add(std::make_unique<engine::ClothComponent>("sheet", std::move(sheet)));
}

// Pins every particle within `radius` of a corner (a clip, as in the hanging sheet).
void clipCorners(cloth::Cloth& cloth, const std::vector<Vector3>& corners, double radius) {
  const cloth::Vector& x = cloth.state().positions;
  for (cloth::Index p = 0; p < cloth.asset().particleCount(); ++p) {
    for (const Vector3& corner : corners) {
      if ((cloth::particle(x, p) - corner).norm() <= radius) {
        cloth.pin(p);
        break;
      }
    }
  }
}

engine::Scene drapeScene(const std::string& name, const SceneOptions& options,
                         BodyDescription obstacle, double sheetHeight) {
  engine::Scene scene = worldScene(name, options, 90);
  addGround(scene, options);
  addBody(scene, options, std::move(obstacle));
  addCloth(scene, options,
           flatSheet(options.resolution, kSheetSize,
                     poseAt(Vector3(0.0, options.dropHeight > 0.0 ? options.dropHeight : sheetHeight,
                                    0.0))),
           false);
  return scene;
}

}  // namespace

engine::Scene buildDrapeSphere(const SceneOptions& options) {
  return drapeScene("drape-sphere", options,
                    BodyDescription::staticBody("sphere", ShapeDescription::sphere(0.3),
                                                poseAt(Vector3(0.0, 0.5, 0.0))),
                    0.9);
}

engine::Scene buildDrapeRod(const SceneOptions& options) {
  // A rod thinner than the sheet's particle spacing (a rail, a clothes line) with a thin margin,
  // lying along x under the sheet's middle; the sheet falls 1.1 m onto it, at 4.6 m/s, more than
  // the rod and its margin in a frame's step.
  BodyDescription rod = BodyDescription::staticBody(
      "rod", ShapeDescription::capsule(options.rodRadius, 0.7),
      poseAt(Vector3(0.0, 0.4, 0.0), 0.5 * std::numbers::pi, Vector3::UnitZ()));
  rod.thickness = 0.002;
  return drapeScene("drape-rod", options, std::move(rod), 1.5);
}

engine::Scene buildDrapePlate(const SceneOptions& options) {
  // A plate 2 mm thick with a 2 mm margin, face up, narrower than the sheet across x (by default)
  // and longer along z: the sheet falls 1.1 m onto it at 4.6 m/s, through the plate and its margin in one
  // step wherever a particle meets its face, and folds down over its two long rims.
  BodyDescription plate =
      BodyDescription::staticBox("plate", Vector3(options.plateHalfWidth, 0.001, 0.6),
                                  poseAt(Vector3(0.0, 0.4, 0.0)));
  plate.thickness = 0.002;
  return drapeScene("drape-plate", options, std::move(plate), 1.5);
}

engine::Scene buildDrapeBlade(const SceneOptions& options) {
  // The same plate stood on its long edge (a blade, a fence): its top rim, 2 mm across with a
  // 2 mm margin, lies between the particles of the sheet falling onto it at 4.6 m/s.
  BodyDescription blade = BodyDescription::staticBox("blade", Vector3(0.001, 0.15, 0.6),
                                                     poseAt(Vector3(0.0, 0.25, 0.0)));
  blade.thickness = 0.002;
  return drapeScene("drape-blade", options, std::move(blade), 1.5);
}

engine::Scene buildDrapeCorner(const SceneOptions& options) {
  // A 0.3 m cube standing on a corner, its long diagonal vertical, the top corner at 0.6 m: the
  // corner meets the sheet inside a triangle, between its particles, and the three edges from it
  // run down under the sheet at 35 degrees.
  const double half = 0.15;
  const double diagonal = half * std::sqrt(3.0);  // m, from the centre to a corner
  // The rotation taking the corner (1, 1, 1) / sqrt(3) to +y.
  const Vector3 corner = Vector3::Ones().normalized();
  const Vector3 axis = corner.cross(Vector3::UnitY());
  const double angle = std::acos(corner.dot(Vector3::UnitY()));
  BodyDescription cube = BodyDescription::staticBox(
      "cube", Vector3::Constant(half), poseAt(Vector3(0.0, 0.6 - diagonal, 0.0), angle, axis));
  return drapeScene("drape-corner", options, std::move(cube), 0.9);
}

engine::Scene buildDrapeBox(const SceneOptions& options) {
  return drapeScene("drape-box", options,
                    BodyDescription::staticBox("box", Vector3::Constant(0.25),
                                               poseAt(Vector3(0.0, 0.25, 0.0))),
                    0.6);
}

engine::Scene buildDrapeCapsule(const SceneOptions& options) {
  // The capsule's axis is its local y; turned a quarter about z it lies along x.
  return drapeScene("drape-capsule", options,
                    BodyDescription::staticBody(
                        "capsule", ShapeDescription::capsule(0.15, 0.3),
                        poseAt(Vector3(0.0, 0.4, 0.0), 0.5 * std::numbers::pi, Vector3::UnitZ())),
                    0.65);
}

engine::Scene buildFold(const SceneOptions& options) {
  engine::Scene scene = worldScene("fold", options, 90);
  addGround(scene, options);
  // The pleat: along v the sheet runs straight, turns up through a half circle of radius r,
  // runs back, turns up again and runs straight: three layers 2r apart, each straight part
  // L = (1 - 2 pi r) / 3 long, so the path has the sheet's length and the pleat no strain.
  cloth::TriangleMesh mesh = flatSheet(options.resolution, kSheetSize, Pose{});
  const double r = 0.03, bottom = 0.3;
  const double pi = std::numbers::pi;
  const double straight = (kSheetSize - 2.0 * pi * r) / 3.0;
  auto pleat = [&](double s) -> std::pair<double, double> {  // arc length -> (z, y)
    const double half = 0.5 * straight;
    if (s <= straight) return {-half + s, bottom};
    s -= straight;
    if (s <= pi * r) return {half + r * std::sin(s / r), bottom + r - r * std::cos(s / r)};
    s -= pi * r;
    if (s <= straight) return {half - s, bottom + 2.0 * r};
    s -= straight;
    if (s <= pi * r)
      return {-half - r * std::sin(s / r), bottom + 3.0 * r - r * std::cos(s / r)};
    s -= pi * r;
    return {-half + s, bottom + 4.0 * r};
  };
  engine::ClothComponent& component = addCloth(scene, options, mesh, true);
  cloth::Vector& x = component.cloth().state().positions;
  for (cloth::Index p = 0; p < component.cloth().asset().particleCount(); ++p) {
    const auto [z, y] = pleat(cloth::particle(x, p).z() + 0.5 * kSheetSize);
    cloth::particle(x, p) = Vector3(cloth::particle(x, p).x(), y, z);
  }
  return scene;
}

engine::Scene buildTwoSheets(const SceneOptions& options) {
  engine::Scene scene = worldScene("two-sheets", options, 90);
  addGround(scene, options);
  const cloth::TriangleMesh lower =
      flatSheet(options.resolution, kSheetSize, poseAt(Vector3(0.0, 0.3, 0.0)));
  const cloth::TriangleMesh upper = flatSheet(
      options.resolution, kSheetSize, poseAt(Vector3(0.1, 0.45, 0.05), degrees(45.0)));
  addCloth(scene, options, merged(lower, upper), true);
  return scene;
}

engine::Scene buildSweep(const SceneOptions& options) {
  engine::Scene scene = worldScene("sweep", options, 60);
  addGround(scene, options);
  // The box crosses z = 0 (the sheet) at 5 m/s and stops with its centre at z = 0.25.
  const double speed = 5.0, start = -0.4, stop = 0.25;
  engine::Path path = engine::keyframedPath({{0.0, poseAt(Vector3(0.0, 1.0, start))},
                                             {(stop - start) / speed,
                                              poseAt(Vector3(0.0, 1.0, stop))}});
  addBody(scene, options, BodyDescription::kinematicBox("box", Vector3::Constant(0.1), path));
  // The sheet hangs in the x-y plane from y = 1.5 to 0.5, clipped at its two top corners.
  cloth::TriangleMesh mesh = cloth::makeGridSheet(options.resolution, kSheetSize, kSheetSize,
                                                  Vector3(-0.5, 1.5, 0.0), -Vector3::UnitY());
  engine::ClothComponent& component = addCloth(scene, options, mesh, false);
  clipCorners(component.cloth(), {Vector3(-0.5, 1.5, 0.0), Vector3(0.5, 1.5, 0.0)}, 0.03);
  return scene;
}

engine::Scene buildBar(const SceneOptions& options) {
  engine::Scene scene = worldScene("bar", options, 45);
  addGround(scene, options);
  // A bar 0.6 m long and 5 mm in radius (2 mm margin), lying along x at the sheet's middle
  // height, moves along z through the sheet at barSpeed from z = -0.3 and stops at z = 0.3,
  // turning at barSpin about z all the while, in the sheet's plane: between the particles, and
  // faster at its ends than in its middle.
  const double start = -0.3, stop = 0.3, speed = options.barSpeed, spin = options.barSpin;
  const double arrival = (stop - start) / speed;  // s
  const engine::Path path = [=](double time) {
    const double t = std::clamp(time, 0.0, arrival);
    Pose pose = poseAt(Vector3(0.0, 1.0, start + speed * t), 0.5 * std::numbers::pi + spin * t,
                       Vector3::UnitZ());
    return pose;
  };
  BodyDescription bar = BodyDescription::kinematicBody(
      "bar", ShapeDescription::capsule(0.005, 0.3), path);
  bar.thickness = 0.002;
  addBody(scene, options, std::move(bar));
  cloth::TriangleMesh mesh = cloth::makeGridSheet(options.resolution, kSheetSize, kSheetSize,
                                                  Vector3(-0.5, 1.5, 0.0), -Vector3::UnitY());
  engine::ClothComponent& component = addCloth(scene, options, mesh, false);
  clipCorners(component.cloth(), {Vector3(-0.5, 1.5, 0.0), Vector3(0.5, 1.5, 0.0)}, 0.03);
  return scene;
}

engine::Scene buildSlope(const SceneOptions& options) {
  engine::Scene scene = worldScene("slope", options, 60);
  const Pose tilt = poseAt(Vector3(0.0, 0.5, 0.0), degrees(options.slopeDegrees), Vector3::UnitZ());
  const double halfThickness = 0.05;
  addBody(scene, options, BodyDescription::staticBox("slope", Vector3(0.5, halfThickness, 0.5), tilt));
  // On the top face, at the cloth's resting distance, turned with the box.
  Pose onTop = tilt;
  onTop.position = tilt.toWorld(Vector3(0.0, halfThickness + kObstacleThickness, 0.0));
  addCloth(scene, options, flatSheet(options.resolution, 0.3, onTop), false);
  return scene;
}

engine::Scene buildHammock(const SceneOptions& options) {
  engine::Scene scene = worldScene("hammock", options, 90);
  addGround(scene, options);
  const double height = 1.0;
  const Vector3 halfExtents(0.1, 0.05, 0.1);
  BodyDescription box = BodyDescription::dynamicBox(
      "box", halfExtents, options.boxMass,
      poseAt(Vector3(0.0, height + halfExtents.y() + 1.1 * kObstacleThickness, 0.0)));
  if (options.ball) {
    // Round, so no corner or edge of it meets the cloth: the coupling alone.
    const double radius = 0.1;
    box = BodyDescription::dynamicBody(
        "box", engine::ShapeDescription::sphere(radius), options.boxMass,
        poseAt(Vector3(0.0, height + radius + 1.1 * kObstacleThickness, 0.0)));
  }
  box.coupled = options.coupled;
  addBody(scene, options, box);
  engine::ClothComponent& component = addCloth(
      scene, options, flatSheet(options.resolution, kSheetSize, poseAt(Vector3(0.0, height, 0.0))),
      false);
  const double h = 0.5 * kSheetSize;
  clipCorners(component.cloth(),
              {Vector3(-h, height, -h), Vector3(h, height, -h), Vector3(-h, height, h),
               Vector3(h, height, h)},
              0.03);
  return scene;
}

}  // namespace largesteps::samples
