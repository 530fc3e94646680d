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

TEST_CASE("fold.json builds the built-in pleated sheet from its OBJ", "[scene_builder]") {
  engine::Scene fromFile = buildFile(sampleFile("fold.json"));
  engine::Scene fromCode = samples::findBuiltInScene("fold")->build(samples::SceneOptions{});
  CHECK(fromFile.world->bodyCount() == 1);
  const cloth::Cloth& a = fromFile.loop->components().front()->cloth();
  const cloth::Cloth& b = fromCode.loop->components().front()->cloth();
  CHECK(a.settings().contact.selfContact);
  CHECK(a.hasTriangleHierarchy());
  REQUIRE(a.asset().triangles().size() == b.asset().triangles().size());
  double restDifference = 0.0;
  for (std::size_t t = 0; t < a.asset().triangles().size(); ++t) {
    CHECK(a.asset().triangles()[t].particles == b.asset().triangles()[t].particles);
    for (int c = 0; c < 3; ++c) {
      restDifference = std::max(restDifference, (a.asset().restCoordinates()[t][c] -
                                                 b.asset().restCoordinates()[t][c]).norm());
    }
  }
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
