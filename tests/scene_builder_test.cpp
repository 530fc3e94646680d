// Scenes built from scene files (engine/scene_builder.h): a small scene with a box, a walking
// torso and a swinging arm parented to it, and a sheet pinned and attached to the arm, runs
// finite with the attached particles exactly on their body's points and the arm exactly at
// torso(t) * arm(t); the scene files of the built-in scenes build what their code builds.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "largesteps/engine/scene_builder.h"
#include "largesteps/engine/scene_file.h"
#include "scene_file_test_support.h"
#include "scenes/built_in_scenes.h"

using namespace largesteps;
using cloth::Vector3;
using engine::Pose;
using testing::dataFolder;

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

engine::Scene buildFile(const std::filesystem::path& file) {
  return engine::buildScene(engine::loadSceneFile(file));
}

std::filesystem::path sampleFile(const char* name) {
  return testing::sourceFolder() / "samples" / "scenes" / "files" / name;
}

// building.json's arm in the world, worked out by hand: the torso moves linearly from
// (0, 1.2, 0) to (0.3, 1.25, 0.1) while turning to 30 degrees about y over 1 s; the arm sits
// 0.2 m along the torso's x and swings 20 sin(2 pi t / 0.5) degrees about z through the
// torso-frame point (0.2, 0.2, 0).
Pose expectedArm(double t) {
  const double s = std::clamp(t, 0.0, 1.0);
  const Pose torso{Vector3(0.0, 1.2, 0.0) + s * Vector3(0.3, 0.05, 0.1),
                   Eigen::Quaterniond(Eigen::AngleAxisd(s * 30.0 * kDegree, Vector3::UnitY()))};
  const double angle = 20.0 * kDegree * std::sin(2.0 * std::numbers::pi * t / 0.5);
  const Eigen::Quaterniond swing(Eigen::AngleAxisd(angle, Vector3::UnitZ()));
  const Vector3 pivot(0.2, 0.2, 0.0);
  const Vector3 local = pivot + swing * (Vector3(0.2, 0.0, 0.0) - pivot);
  return Pose{torso.toWorld(local), torso.orientation * swing};
}

void checkSamePositions(const cloth::Cloth& a, const cloth::Cloth& b, double tolerance) {
  REQUIRE(a.state().positions.size() == b.state().positions.size());
  CHECK((a.state().positions - b.state().positions).lpNorm<Eigen::Infinity>() <= tolerance);
}

std::vector<cloth::Index> constrainedParticles(cloth::Cloth& cloth) {
  std::vector<cloth::Index> particles;
  for (const auto& constraint : cloth.constraints())
    particles.push_back(constraint.particle);
  return particles;
}

}  // namespace

TEST_CASE("a built scene file runs, attached pins ride their body, a child moves with its parent",
          "[scene_builder]") {
  engine::Scene scene = buildFile(dataFolder() / "building.json");
  REQUIRE(scene.world != nullptr);
  CHECK(scene.frames == 10);
  CHECK(scene.loop->framePeriod() == 1.0 / 30.0);
  const engine::PhysicsWorld& world = *scene.world;
  REQUIRE(world.bodyCount() == 4);
  const int arm = world.findBody("arm");
  CHECK(arm == 3);
  CHECK(world.motion(world.findBody("box")) == engine::Motion::Static);
  CHECK(world.motion(world.findBody("torso")) == engine::Motion::Kinematic);
  CHECK(world.motion(arm) == engine::Motion::Kinematic);

  engine::ClothComponent& flag = *scene.loop->components().front();
  CHECK(flag.name() == "flag");
  cloth::Cloth& cloth = flag.cloth();
  CHECK(cloth.asset().particleCount() == 64);
  // The u1v1 corner pinned, the v0 edge (particles 0..7) attached to the arm.
  CHECK(constrainedParticles(cloth) == std::vector<cloth::Index>{63, 0, 1, 2, 3, 4, 5, 6, 7});
  REQUIRE(flag.attachments().count() == 8);
  for (const auto& attachment : flag.attachments().attachments()) {
    CHECK(attachment.body == arm);
    const Vector3 start = expectedArm(0.0).toWorld(attachment.localPoint);
    CHECK((start - cloth::particle(cloth.state().positions, attachment.particle)).norm() < 1e-12);
  }

  for (int frame = 1; frame <= scene.frames; ++frame) {
    const engine::FrameRecord record = scene.loop->tick();
    CHECK(!record.components.front().profile.failed);
    REQUIRE(cloth.state().positions.allFinite());
    const double t = record.time;
    const Pose pose = world.poseOf(arm);
    const Pose expected = expectedArm(t);
    CHECK((pose.position - expected.position).norm() < 1e-12);
    CHECK(pose.orientation.angularDistance(expected.orientation) < 1e-12);
    for (const auto& attachment : flag.attachments().attachments()) {
      const Vector3 point = world.poseAt(arm, t).toWorld(attachment.localPoint);
      CHECK((point - cloth::particle(cloth.state().positions, attachment.particle)).norm() <
            1e-12);
    }
  }
}

TEST_CASE("a scene file with every kind of body and cloth builds", "[scene_builder]") {
  engine::Scene scene = buildFile(dataFolder() / "full.json");
  const engine::PhysicsWorld& world = *scene.world;
  REQUIRE(world.bodyCount() == 5);
  CHECK(world.motion(0) == engine::Motion::Static);
  CHECK(world.motion(1) == engine::Motion::Kinematic);
  CHECK(world.motion(2) == engine::Motion::Kinematic);  // oscillating, parented to the torso
  CHECK(world.motion(3) == engine::Motion::Dynamic);
  CHECK(world.motion(4) == engine::Motion::Static);
  REQUIRE(scene.loop->components().size() == 2);
  const engine::ClothComponent& cape = *scene.loop->components()[0];
  CHECK(cape.budgetMs() == 4.5);
  CHECK(cape.cloth().hasTriangleHierarchy());
  CHECK(cape.cloth().settings().gravity == Vector3(0.0, -9.0, 0.5));
  CHECK(cape.cloth().settings().threads == 2);
  const cloth::AirSettings& air = cape.cloth().settings().air;  // the scene's wind
  CHECK(!air.enabled);
  CHECK(air.density == 1.1);
  CHECK(air.dragCoefficient == 1.0);
  CHECK(air.liftCoefficient == 0.2);
  CHECK(air.windVelocity == Vector3(4.0, 0.0, 1.0));
  CHECK(air.gustStrength == 0.3);
  CHECK(air.gustPeriod == 2.5);
  CHECK(air.gustLength == 5.0);
  CHECK(air.turbulence == 0.1);
  CHECK(air.seed == 7);
  CHECK(cape.cloth().settings().material.stretchStiffness == 3000.0);
  CHECK(cape.cloth().settings().stepper.maxHalvings == 6);
  CHECK(cape.cloth().settings().solver.maxIterations == 200);
  CHECK(cape.cloth().settings().integrator == cloth::IntegratorKind::SymplecticEuler);
  engine::ClothComponent& patch = *scene.loop->components()[1];
  CHECK(patch.cloth().asset().particleCount() == 6);
  CHECK(constrainedParticles(patch.cloth()) == std::vector<cloth::Index>{0, 5});
}

TEST_CASE("a description made in code with a pin outside its cloth is refused by key path",
          "[scene_builder]") {
  engine::SceneDescription description;
  engine::ClothDescription sheet;
  sheet.name = "sheet";
  sheet.mesh.resolution = 4;
  engine::ParticleSelection pin;
  pin.index = 99;
  sheet.pins.push_back(pin);
  description.cloths.push_back(sheet);
  CHECK_THROWS_WITH(engine::buildScene(description),
                    "cloths[0].pins[0]: expected a particle index in 0..15, got 99");
}

TEST_CASE("hanging-sheet.json builds the built-in hanging sheet", "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("hanging-sheet.json"));
  engine::Scene fromCode = samples::findBuiltInScene("hanging-sheet")->build(samples::SceneOptions{});
  CHECK(fromFile.name == fromCode.name);
  CHECK(fromFile.frames == fromCode.frames);
  CHECK(fromFile.loop->framePeriod() == fromCode.loop->framePeriod());
  CHECK(fromFile.world == nullptr);
  cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  cloth::Cloth& b = fromCode.loop->components().front()->cloth();
  CHECK(a.asset().particleCount() == b.asset().particleCount());
  CHECK(constrainedParticles(a) == constrainedParticles(b));
  CHECK(constrainedParticles(a).size() == 2);
  checkSamePositions(a, b, 0.0);
  for (int frame = 1; frame <= 5; ++frame) {
    fromFile.loop->tick();
    fromCode.loop->tick();
    INFO("frame " << frame);
    checkSamePositions(a, b, 1e-12);
  }
}

TEST_CASE("drape-sphere.json builds the built-in drape over a sphere", "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("drape-sphere.json"));
  engine::Scene fromCode = samples::findBuiltInScene("drape-sphere")->build(samples::SceneOptions{});
  CHECK(fromFile.frames == fromCode.frames);
  REQUIRE(fromFile.world->bodyCount() == fromCode.world->bodyCount());
  for (int k = 0; k < fromCode.world->bodyCount(); ++k) {
    CHECK(fromFile.world->name(k) == fromCode.world->name(k));
    CHECK(fromFile.world->poseOf(k).position == fromCode.world->poseOf(k).position);
    CHECK(fromFile.world->body(k).getFriction() == fromCode.world->body(k).getFriction());
  }
  const cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  const cloth::Cloth& b = fromCode.loop->components().front()->cloth();
  CHECK(!a.settings().contact.selfContact);
  checkSamePositions(a, b, 0.0);
  for (int frame = 1; frame <= 2; ++frame) {
    fromFile.loop->tick();
    fromCode.loop->tick();
    checkSamePositions(a, b, 1e-12);
  }
}

namespace {

// Checks that both cloths have the same triangles, corner for corner; returns the largest
// difference of their rest (u, v) coordinates (m).
double sameTrianglesRestDifference(const cloth::Cloth& a, const cloth::Cloth& b) {
  double largest = 0.0;
  for (std::size_t t = 0; t < a.asset().triangles().size(); ++t) {
    CHECK(a.asset().triangles()[t].particles == b.asset().triangles()[t].particles);
    for (int c = 0; c < 3; ++c) {
      largest = std::max(largest, (a.asset().restCoordinates()[t][c] -
                                   b.asset().restCoordinates()[t][c]).norm());
    }
  }
  return largest;
}

}  // namespace

TEST_CASE("fold.json builds the built-in pleated sheet from its OBJ", "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("fold.json"));
  engine::Scene fromCode = samples::findBuiltInScene("fold")->build(samples::SceneOptions{});
  CHECK(fromFile.world->bodyCount() == 1);
  const cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  const cloth::Cloth& b = fromCode.loop->components().front()->cloth();
  CHECK(a.settings().contact.selfContact);
  CHECK(a.hasTriangleHierarchy());
  REQUIRE(a.asset().triangles().size() == b.asset().triangles().size());
  const double restDifference = sameTrianglesRestDifference(a, b);
  CHECK(restDifference < 1e-9);  // the OBJ has 10 significant digits
  checkSamePositions(a, b, 1e-9);
}

TEST_CASE("the complete example of docs/scene_format.md loads, builds and runs", "[scene_builder]") {
  std::ifstream stream(testing::sourceFolder() / "docs" / "scene_format.md");
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  const std::string text = buffer.str();
  const std::size_t start = text.find("```json\n");
  REQUIRE(start != std::string::npos);
  const std::size_t end = text.find("```", start + 8);
  const testing::ScratchFolder folder("example");
  engine::Scene scene = buildFile(folder.write("flag.json", text.substr(start + 8, end - start - 8)));
  CHECK(scene.name == "flag");
  REQUIRE(scene.world->bodyCount() == 4);
  CHECK(scene.world->motion(scene.world->findBody("pole")) == engine::Motion::Kinematic);
  cloth::Cloth& flag = scene.loop->components().front()->cloth();
  CHECK(flag.settings().air.enabled);
  CHECK(scene.loop->components().front()->attachments().count() == 24);
  for (int frame = 0; frame < 3; ++frame) {
    CHECK(!scene.loop->tick().components.front().profile.failed);
    CHECK(flag.state().positions.allFinite());
  }
}

// The other built-in scenes as files (samples/scenes/files/): each builds what its code builds.
namespace {

engine::Scene buildBuiltIn(const char* name) {
  return samples::findBuiltInScene(name)->build(samples::SceneOptions{});
}

// The file's camera is the one `largesteps run NAME` renders the built-in scene from.
void checkSameCamera(const char* file, const char* name) {
  const engine::CameraDescription a = engine::loadSceneFile(sampleFile(file)).camera;
  const engine::CameraDescription& b = samples::findBuiltInScene(name)->camera;
  CHECK(a.position == b.position);
  CHECK(a.target == b.target);
  CHECK(a.fieldOfViewDegrees == b.fieldOfViewDegrees);
  CHECK(a.follow == b.follow);
}

void checkSameShape(const engine::ShapeDescription& a, const engine::ShapeDescription& b) {
  REQUIRE(a.kind == b.kind);
  switch (a.kind) {
    case engine::ShapeKind::Plane:
      CHECK(a.normal == b.normal);
      CHECK(a.offset == b.offset);
      break;
    case engine::ShapeKind::Box: CHECK(a.halfExtents == b.halfExtents); break;
    case engine::ShapeKind::Sphere: CHECK(a.radius == b.radius); break;
    case engine::ShapeKind::Capsule:
      CHECK(a.radius == b.radius);
      CHECK(a.halfHeight == b.halfHeight);
      break;
    case engine::ShapeKind::TriangleMesh:
      CHECK(a.vertices == b.vertices);
      CHECK(a.triangles == b.triangles);
      break;
  }
}

// Names, motions, shapes, friction and mass exactly; poses (now) within `tolerance` (m, rad).
void checkSameBodies(const engine::PhysicsWorld& a, const engine::PhysicsWorld& b,
                     double tolerance) {
  REQUIRE(a.bodyCount() == b.bodyCount());
  for (int k = 0; k < a.bodyCount(); ++k) {
    INFO("body " << k << " (" << b.name(k) << ")");
    CHECK(a.name(k) == b.name(k));
    CHECK(a.motion(k) == b.motion(k));
    checkSameShape(a.shapeOf(k), b.shapeOf(k));
    CHECK(a.body(k).getFriction() == b.body(k).getFriction());
    CHECK(a.body(k).getInvMass() == b.body(k).getInvMass());
    const Pose pa = a.poseOf(k), pb = b.poseOf(k);
    CHECK((pa.position - pb.position).lpNorm<Eigen::Infinity>() <= tolerance);
    CHECK(pa.orientation.angularDistance(pb.orientation) <= tolerance);
  }
}

// The cloths' meshes, rest shapes (within restTolerance, m), masses, pins and contact settings;
// the initial positions within positionTolerance (m).
void checkSameCloth(cloth::Cloth& a, cloth::Cloth& b, double restTolerance,
                    double positionTolerance) {
  REQUIRE(a.asset().particleCount() == b.asset().particleCount());
  REQUIRE(a.asset().triangles().size() == b.asset().triangles().size());
  const double restDifference = sameTrianglesRestDifference(a, b);
  CHECK(restDifference <= restTolerance);
  double massDifference = 0.0;
  for (std::size_t p = 0; p < a.masses().size(); ++p)
    massDifference = std::max(massDifference, std::abs(a.masses()[p] - b.masses()[p]));
  CHECK(massDifference <= 1e-15);
  CHECK(constrainedParticles(a) == constrainedParticles(b));
  CHECK(a.settings().contact.selfContact == b.settings().contact.selfContact);
  CHECK(a.settings().contact.thickness == b.settings().contact.thickness);
  CHECK(a.hasTriangleHierarchy() == b.hasTriangleHierarchy());
  CHECK(a.settings().air.enabled == b.settings().air.enabled);
  CHECK(a.settings().gravity == b.settings().gravity);
  checkSamePositions(a, b, positionTolerance);
}

// Ticks both scenes `frames` times: after each frame the cloths agree within `tolerance` (m),
// took the same steps and hold the same contacts, and the bodies are where the other's are.
// Returns the code scene's largest contact count, so a test can tell contact was reached.
int runSideBySide(engine::Scene& fromFile, engine::Scene& fromCode, int frames,
                  double tolerance) {
  cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  cloth::Cloth& b = fromCode.loop->components().front()->cloth();
  int mostContacts = 0;
  for (int frame = 1; frame <= frames; ++frame) {
    const cloth::FrameProfile pa = fromFile.loop->tick().components.front().profile;
    const cloth::FrameProfile pb = fromCode.loop->tick().components.front().profile;
    INFO("frame " << frame);
    CHECK(!pb.failed);
    CHECK(pa.steps == pb.steps);
    CHECK(pa.contacts == pb.contacts);
    CHECK(pa.selfContacts == pb.selfContacts);
    CHECK(pa.edgeContacts == pb.edgeContacts);
    checkSamePositions(a, b, tolerance);
    if (fromCode.world != nullptr) checkSameBodies(*fromFile.world, *fromCode.world, tolerance);
    mostContacts = std::max(mostContacts, pb.contacts + pb.edgeContacts);
  }
  return mostContacts;
}

void checkSameScene(engine::Scene& fromFile, engine::Scene& fromCode) {
  CHECK(fromFile.name == fromCode.name);
  CHECK(fromFile.frames == fromCode.frames);
  CHECK(fromFile.loop->framePeriod() == fromCode.loop->framePeriod());
  REQUIRE(fromFile.loop->components().size() == 1);
  REQUIRE(fromCode.loop->components().size() == 1);
  CHECK(fromFile.loop->components().front()->name() == fromCode.loop->components().front()->name());
  REQUIRE((fromFile.world == nullptr) == (fromCode.world == nullptr));
}

}  // namespace

TEST_CASE("free-fall.json builds the built-in free fall", "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("free-fall.json"));
  engine::Scene fromCode = buildBuiltIn("free-fall");
  checkSameScene(fromFile, fromCode);
  checkSameCamera("free-fall.json", "free-fall");
  CHECK(fromFile.world == nullptr);
  cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  cloth::Cloth& b = fromCode.loop->components().front()->cloth();
  CHECK(constrainedParticles(a).empty());
  checkSameCloth(a, b, 0.0, 0.0);
  runSideBySide(fromFile, fromCode, 5, 1e-12);
}

namespace {

// A drape file against its built-in scene: the same scene, camera, bodies (exactly) and cloth,
// and 8 frames side by side, far enough for the sheet to land (friction and thickness then count).
void checkDrapeFile(const std::string& name) {
  const std::string file = name + ".json";
  engine::Scene fromFile = buildFile(sampleFile(file.c_str()));
  engine::Scene fromCode = buildBuiltIn(name.c_str());
  checkSameScene(fromFile, fromCode);
  checkSameCamera(file.c_str(), name.c_str());
  checkSameBodies(*fromFile.world, *fromCode.world, 0.0);
  checkSameCloth(fromFile.loop->components().front()->cloth(),
                 fromCode.loop->components().front()->cloth(), 0.0, 0.0);
  CHECK(runSideBySide(fromFile, fromCode, 8, 1e-12) > 0);
}

}  // namespace

TEST_CASE("drape-box.json builds the built-in drape over a cube", "[scene_builder]") {
  checkDrapeFile("drape-box");
}

TEST_CASE("drape-capsule.json builds the built-in drape over a lying capsule", "[scene_builder]") {
  // 90 degrees in the file is 0.5 pi in the code to the bit, so the capsule lies exactly alike.
  checkDrapeFile("drape-capsule");
}

TEST_CASE("two-sheets.json builds the built-in pair of sheets as one cloth from its OBJ",
          "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("two-sheets.json"));
  engine::Scene fromCode = buildBuiltIn("two-sheets");
  checkSameScene(fromFile, fromCode);
  checkSameCamera("two-sheets.json", "two-sheets");
  checkSameBodies(*fromFile.world, *fromCode.world, 0.0);
  cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  CHECK(a.asset().particleCount() == 2 * 32 * 32);
  CHECK(a.settings().contact.selfContact);
  CHECK(a.hasTriangleHierarchy());
  // The rest shape is exact: (u, v) are whole grid steps and uvScale is 1/31 to the bit. The
  // positions are shortest round-trip decimals, which tinyobjloader reads to within a few
  // units in the last place (it sums the digits' values rather than rounding once).
  checkSameCloth(a, fromCode.loop->components().front()->cloth(), 0.0, 1e-15);
  runSideBySide(fromFile, fromCode, 5, 1e-12);
}

TEST_CASE("sweep.json builds the built-in sweep, its box on the same keyframed path",
          "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("sweep.json"));
  engine::Scene fromCode = buildBuiltIn("sweep");
  checkSameScene(fromFile, fromCode);
  checkSameCamera("sweep.json", "sweep");
  checkSameBodies(*fromFile.world, *fromCode.world, 0.0);
  const int box = fromFile.world->findBody("box");
  CHECK(fromFile.world->motion(box) == engine::Motion::Kinematic);
  // The keys are the code's keys (0.13 s is (0.25 + 0.4) / 5 to the bit): the same path.
  for (const double t : {0.0, 0.05, 0.1, 0.13, 0.5}) {
    INFO("t = " << t);
    CHECK(fromFile.world->poseAt(box, t).position == fromCode.world->poseAt(box, t).position);
  }
  CHECK(fromFile.world->poseAt(box, 1.0).position == Vector3(0.0, 1.0, 0.25));
  cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  cloth::Cloth& b = fromCode.loop->components().front()->cloth();
  CHECK(constrainedParticles(a) == std::vector<cloth::Index>{0, 31});
  // The code's grid runs v along -y; the file turns the grid's +z onto -y by 90 degrees about
  // x, a quaternion of cos and sin of 45 degrees, which no file can make exact: y and z are
  // off by up to 2.2e-16 m (an ulp of 1.5).
  checkSameCloth(a, b, 0.0, 2.3e-16);
  // Until the box reaches the sheet (during frame 2) the runs agree to round-off. From its
  // first touch on they part: the built-in sweep is that sensitive by itself (the code's own
  // sheet moved by 1e-15 m along x, y or z takes a different contact set in frame 2 and is
  // centimetres off by frame 5), so the round-off above cannot be held to 1e-12 there.
  runSideBySide(fromFile, fromCode, 1, 1e-12);
  // With the code's positions copied in (all else as the file built it), the two run to the
  // same bits through the box's crossing: everything else the file describes -- the box, its
  // path, the ground, friction, thickness, pins, mesh and solver -- is the code's.
  engine::Scene again = buildFile(sampleFile("sweep.json"));
  engine::Scene reference = buildBuiltIn("sweep");
  again.loop->components().front()->cloth().state().positions =
      reference.loop->components().front()->cloth().state().positions;
  CHECK(runSideBySide(again, reference, 5, 0.0) > 0);
}

TEST_CASE("slope.json builds the built-in slope at 20 degrees", "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("slope.json"));
  engine::Scene fromCode = buildBuiltIn("slope");  // SceneOptions: 20 degrees, friction 0.5
  checkSameScene(fromFile, fromCode);
  checkSameCamera("slope.json", "slope");
  // No ground; the box's 20 degrees are the same expression in file and code.
  REQUIRE(fromFile.world->bodyCount() == 1);
  checkSameBodies(*fromFile.world, *fromCode.world, 0.0);
  CHECK(fromFile.world->body(0).getFriction() == Approx(0.5));
  // The sheet's corner is the code's to 17 digits, turned by the same quaternion.
  checkSameCloth(fromFile.loop->components().front()->cloth(),
                 fromCode.loop->components().front()->cloth(), 0.0, 1e-15);
  // The sheet lies on the box from the first frame.
  CHECK(runSideBySide(fromFile, fromCode, 5, 1e-12) > 0);
}

TEST_CASE("hammock.json builds the built-in hammock and its dynamic box", "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("hammock.json"));
  engine::Scene fromCode = buildBuiltIn("hammock");
  checkSameScene(fromFile, fromCode);
  checkSameCamera("hammock.json", "hammock");
  checkSameBodies(*fromFile.world, *fromCode.world, 0.0);
  const int box = fromFile.world->findBody("box");
  CHECK(fromFile.world->motion(box) == engine::Motion::Dynamic);
  CHECK(fromFile.world->body(box).getInvMass() == 1.0);
  cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  CHECK(constrainedParticles(a).size() == 4);  // below 64x64 a 3 cm clip holds the corner only
  checkSameCloth(a, fromCode.loop->components().front()->cloth(), 0.0, 0.0);
  // The box lands in the first frames; its pose (Bullet's) after each frame must agree too,
  // which it does only if the cloth pushes both boxes alike (coupled).
  CHECK(runSideBySide(fromFile, fromCode, 5, 1e-12) > 0);
  CHECK(fromFile.world->poseOf(box).position.y() < 1.061);
}
