// Scene files (engine/scene_file.h, docs/scene_format.md): a file with every key set loads
// with every value as written, an empty one with every default, and each kind of bad input
// (unknown key, wrong type, value out of range, missing file, JSON syntax, bad OBJ meshes, pins
// outside the cloth, names that name nothing) gives a SceneFileError naming the file, the key
// path and what was expected. Truncated and corrupted files load or throw SceneFileError,
// nothing else. (OBJ import: obj_mesh_test.cpp.)

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "largesteps/engine/scene_file.h"
#include "scene_file_test_support.h"

using namespace largesteps;
using Catch::Matchers::Contains;
using cloth::Vector3;
using engine::SceneFileError;
using testing::dataFolder;

namespace {

// Loads `file` expecting a SceneFileError at `keyPath`, and returns its message.
std::string failureAt(const std::filesystem::path& file, const std::string& keyPath) {
  try {
    engine::loadSceneFile(file);
  } catch (const SceneFileError& e) {
    INFO(e.what());
    CHECK(e.keyPath() == keyPath);
    CHECK_THAT(e.what(), Contains(file.filename().string()));
    CHECK_THAT(e.what(), Contains(keyPath + ": expected "));
    return e.what();
  }
  FAIL("no SceneFileError from " << file);
  return {};
}

}  // namespace

TEST_CASE("a scene file with every key set loads every value as written", "[scene_file]") {
  const engine::SceneDescription s = engine::loadSceneFile(dataFolder() / "full.json");
  CHECK(s.name == "everything");
  CHECK(s.framesPerSecond == 60.0);
  CHECK(s.frames == 48);
  CHECK(s.gravity == Vector3(0.0, -9.0, 0.5));
  CHECK(!s.wind.enabled);
  CHECK(s.wind.density == 1.1);
  CHECK(s.wind.dragCoefficient == 1.0);
  CHECK(s.wind.liftCoefficient == 0.2);
  CHECK(s.wind.windVelocity == Vector3(4.0, 0.0, 1.0));
  CHECK(s.wind.gustStrength == 0.3);
  CHECK(s.wind.gustPeriod == 2.5);
  CHECK(s.wind.gustLength == 5.0);
  CHECK(s.wind.turbulence == 0.1);
  CHECK(s.wind.seed == 7);
  CHECK(s.camera.position == Vector3(1.0, 2.0, 3.0));
  CHECK(s.camera.target == Vector3(0.0, 1.0, 0.0));
  CHECK(s.camera.fieldOfViewDegrees == 55.0);
  CHECK(s.camera.follow == "torso");
  CHECK(s.camera.followOffset == Vector3(0.5, 0.5, 2.0));
  CHECK(s.render.width == 640);
  CHECK(s.render.height == 480);

  REQUIRE(s.bodies.size() == 5);
  const auto& floor = s.bodies[0];
  CHECK(floor.name == "floor");
  CHECK(floor.shape.kind == engine::ShapeKind::Plane);
  CHECK(floor.shape.normal == Vector3(0.0, 2.0, 0.0));
  CHECK(floor.shape.offset == -0.1);
  CHECK(floor.friction == 0.4);
  CHECK(floor.thickness == 0.02);
  CHECK(floor.colour == Vector3(0.1, 0.2, 0.3));
  CHECK(floor.motion.kind == engine::MotionKind::Static);
  const auto& torso = s.bodies[1];
  CHECK(torso.shape.size == Vector3(0.4, 0.6, 0.2));
  CHECK(torso.friction == 0.3);
  REQUIRE(torso.motion.kind == engine::MotionKind::Keyframed);
  REQUIRE(torso.motion.keys.size() == 2);
  CHECK(torso.motion.keys[0].time == 0.0);
  CHECK(torso.motion.keys[0].pose.position == Vector3(0.0, 1.0, 0.0));
  CHECK(torso.motion.keys[0].pose.rotation.angleDegrees == 0.0);
  CHECK(torso.motion.keys[1].time == 2.0);
  CHECK(torso.motion.keys[1].pose.position == Vector3(1.0, 1.0, 0.0));
  CHECK(torso.motion.keys[1].pose.rotation.axis == Vector3(0.0, 1.0, 0.0));
  CHECK(torso.motion.keys[1].pose.rotation.angleDegrees == 90.0);
  const auto& arm = s.bodies[2];
  CHECK(arm.shape.kind == engine::ShapeKind::Capsule);
  CHECK(arm.shape.radius == 0.05);
  CHECK(arm.shape.length == 0.4);
  CHECK(arm.parent == "torso");
  CHECK(arm.pose.position == Vector3(0.3, 0.0, 0.0));
  CHECK(arm.pose.rotation.axis == Vector3(0.0, 0.0, 1.0));
  CHECK(arm.pose.rotation.angleDegrees == 10.0);
  CHECK(!arm.coupled);
  REQUIRE(arm.motion.kind == engine::MotionKind::Oscillate);
  const auto& swing = arm.motion.oscillation;
  CHECK(swing.pivot == Vector3(0.25, 0.2, 0.0));
  CHECK(swing.axis == Vector3(1.0, 0.0, 0.0));
  CHECK(swing.amplitudeDegrees == 45.0);
  CHECK(swing.period == 1.5);
  CHECK(swing.phaseDegrees == 90.0);
  CHECK(swing.start == 0.5);
  CHECK(swing.stop == 4.0);
  const auto& ball = s.bodies[3];
  CHECK(ball.shape.kind == engine::ShapeKind::Sphere);
  CHECK(ball.shape.radius == 0.1);
  REQUIRE(ball.motion.kind == engine::MotionKind::Dynamic);
  CHECK(ball.motion.mass == 2.0);
  CHECK(ball.motion.velocity == Vector3(1.0, 0.0, 0.0));
  CHECK(ball.motion.angularVelocityDegrees == Vector3(0.0, 90.0, 0.0));
  const auto& rock = s.bodies[4];
  CHECK(rock.shape.kind == engine::ShapeKind::TriangleMesh);
  CHECK(rock.shape.scale == 0.5);
  CHECK(rock.shape.obj.positions.size() == 6);
  CHECK(rock.shape.obj.file.filename() == "quad.obj");
  CHECK(rock.pose.rotation.angleDegrees == -90.0);

  REQUIRE(s.cloths.size() == 2);
  const auto& cape = s.cloths[0];
  CHECK(cape.name == "cape");
  CHECK(cape.mesh.kind == engine::ClothMeshKind::Grid);
  CHECK(cape.mesh.resolution == 8);
  CHECK(cape.mesh.width == 0.6);
  CHECK(cape.mesh.height == 0.9);
  CHECK(cape.pose.position == Vector3(-0.3, 1.4, 0.1));
  CHECK(cape.pose.rotation.angleDegrees == 90.0);
  const cloth::ClothMaterial& m = cape.material;
  CHECK(m.density == 0.2);
  CHECK(m.stretchStiffness == 3000.0);
  CHECK(m.shearStiffness == 300.0);
  CHECK(m.bendStiffness == 0.002);
  CHECK(m.bendModel == cloth::BendModel::Quadratic);
  CHECK(m.stretchDampingRatio == 0.01);
  CHECK(m.shearDampingRatio == 0.03);
  CHECK(m.bendDampingRatio == 0.04);
  CHECK(m.stretchU == 0.95);
  CHECK(m.stretchV == 1.05);
  REQUIRE(cape.pins.size() == 2);
  CHECK(cape.pins[0].kind == engine::SelectionKind::Index);
  CHECK(cape.pins[0].index == 3);
  CHECK(cape.pins[1].kind == engine::SelectionKind::GridPoint);
  CHECK((cape.pins[1].i == 4 && cape.pins[1].j == 0));
  REQUIRE(cape.attachments.size() == 1);
  CHECK(cape.attachments[0].body == "torso");
  REQUIRE(cape.attachments[0].particles.size() == 2);
  CHECK(cape.attachments[0].particles[0].kind == engine::SelectionKind::Corner);
  CHECK(cape.attachments[0].particles[0].corner == engine::GridCorner::U0V0);
  CHECK(cape.attachments[0].particles[0].radius == 0.0);
  CHECK(cape.attachments[0].particles[1].kind == engine::SelectionKind::Near);
  CHECK(cape.attachments[0].particles[1].point == Vector3(0.3, 0.5, 0.1));
  CHECK(cape.attachments[0].particles[1].radius == 0.05);
  CHECK(cape.contact.selfContact);
  CHECK(cape.contact.thickness == 0.005);
  CHECK(cape.frontColour == Vector3(0.9, 0.1, 0.1));
  CHECK(cape.backColour == Vector3(0.1, 0.1, 0.9));
  const engine::SolverDescription& solver = cape.solver;
  CHECK(solver.integrator == cloth::IntegratorKind::SymplecticEuler);
  CHECK(solver.linearSolver.preconditioner == cloth::Preconditioner::BlockJacobi);
  CHECK(solver.linearSolver.stoppingRule == cloth::StoppingRule::Residual);
  CHECK(solver.linearSolver.tolerance == 0.01);
  CHECK(solver.linearSolver.maxIterations == 200);
  CHECK(solver.linearSolver.warmStart);
  CHECK(solver.stepper.maxStepSize == 0.005);
  CHECK(solver.stepper.stretchChangeLimit == 0.1);
  CHECK(solver.stepper.strainLimit == 0.5);
  CHECK(solver.stepper.maxHalvings == 6);
  CHECK(solver.stepper.growAfter == 3);
  CHECK(!solver.stepper.adaptive);
  CHECK(solver.threads == 2);
  CHECK(solver.budgetMs == 4.5);
  const auto& patch = s.cloths[1];
  CHECK(patch.mesh.kind == engine::ClothMeshKind::Obj);
  CHECK(patch.mesh.scale == 2.0);
  CHECK(patch.mesh.uvScale == 1.5);
  CHECK(patch.mesh.obj.triangles.size() == 4);
  REQUIRE(patch.pins.size() == 2);
  CHECK(patch.pins[0].kind == engine::SelectionKind::Near);
  CHECK(patch.pins[1].index == 5);
}

TEST_CASE("an empty scene file and one with an empty cloth give the documented defaults",
          "[scene_file]") {
  const testing::ScratchFolder folder("defaults");
  const engine::SceneDescription empty = engine::loadSceneFile(folder.write("empty.json", "{}"));
  CHECK(empty.name == "empty");
  CHECK(empty.framesPerSecond == 30.0);
  CHECK(empty.frames == 120);
  CHECK(empty.gravity == Vector3(0.0, -9.81, 0.0));
  CHECK(!empty.wind.enabled);
  CHECK(empty.camera.fieldOfViewDegrees == 40.0);
  CHECK(empty.camera.follow.empty());
  CHECK(empty.render.width == 1280);
  CHECK(empty.render.height == 720);
  CHECK(empty.bodies.empty());
  CHECK(empty.cloths.empty());

  const engine::SceneDescription one = engine::loadSceneFile(
      folder.write("one.json", R"({"cloths": [{}], "bodies": [{}], "wind": {}})"));
  CHECK(one.wind.enabled);  // a wind object asks for wind
  CHECK(one.wind.density == 1.2);
  CHECK(one.wind.dragCoefficient == 1.2);
  CHECK(one.wind.liftCoefficient == 0.3);
  CHECK(one.wind.gustPeriod == 3.0);
  CHECK(one.wind.gustLength == 6.0);
  REQUIRE(one.bodies.size() == 1);
  const auto& body = one.bodies[0];
  CHECK(body.name == "body0");
  CHECK(body.shape.kind == engine::ShapeKind::Box);
  CHECK(body.shape.size == Vector3::Constant(1.0));
  CHECK(body.motion.kind == engine::MotionKind::Static);
  CHECK(body.friction == 0.5);
  CHECK(body.thickness == 0.01);
  CHECK(body.coupled);
  CHECK(body.parent.empty());
  REQUIRE(one.cloths.size() == 1);
  const auto& cloth = one.cloths[0];
  CHECK(cloth.name == "cloth");
  CHECK(cloth.mesh.kind == engine::ClothMeshKind::Grid);
  CHECK(cloth.mesh.resolution == 32);
  CHECK(cloth.mesh.width == 1.0);
  CHECK(cloth.mesh.height == 1.0);
  CHECK(cloth.pose.position == Vector3::Zero());
  CHECK(cloth.pose.rotation.angleDegrees == 0.0);
  const cloth::ClothMaterial defaults;
  CHECK(cloth.material.density == defaults.density);
  CHECK(cloth.material.stretchStiffness == defaults.stretchStiffness);
  CHECK(cloth.material.shearStiffness == defaults.shearStiffness);
  CHECK(cloth.material.bendStiffness == defaults.bendStiffness);
  CHECK(cloth.material.stretchDampingRatio == defaults.stretchDampingRatio);
  CHECK(cloth.pins.empty());
  CHECK(cloth.attachments.empty());
  CHECK(!cloth.contact.selfContact);
  CHECK(cloth.contact.thickness == cloth::ContactSettings{}.thickness);
  CHECK(cloth.solver.integrator == cloth::IntegratorKind::ImplicitEuler);
  CHECK(cloth.solver.linearSolver.tolerance == cloth::PcgSettings{}.tolerance);
  CHECK(cloth.solver.linearSolver.maxIterations == cloth::PcgSettings{}.maxIterations);
  CHECK(cloth.solver.stepper.maxStepSize == 0.0);
  CHECK(cloth.solver.stepper.strainLimit == cloth::StepperSettings{}.strainLimit);
  CHECK(cloth.solver.threads == 0);
  CHECK(cloth.solver.budgetMs == 0.0);
}

TEST_CASE("each kind of bad scene file names the file, the key path and what was expected",
          "[scene_file]") {
  const testing::ScratchFolder folder("bad");
  const std::string data = dataFolder().string();
  struct Case {
    const char* file;
    std::string text;
    std::string keyPath;
    std::string alsoSays;
  };
  const std::vector<Case> cases = {
      {"unknown-key", R"({"frams": 10})", "frams", "one of the keys"},
      {"unknown-nested-key", R"({"cloths": [{"material": {"strech": 5}}]})",
       "cloths[0].material.strech", "stretch"},
      {"wrong-type", R"({"frames": "ten"})", "frames", "an integer in 1..10000000, got \"ten\""},
      {"wrong-vector", R"({"gravity": [0, "down", 0]})", "gravity", "an array of 3 numbers"},
      {"out-of-range", R"({"cloths": [{"material": {"stretch": -3}}]})",
       "cloths[0].material.stretch", "expected a number > 0 (N/m), got -3"},
      {"not-an-integer", R"({"cloths": [{"mesh": {"resolution": 3.5}}]})",
       "cloths[0].mesh.resolution", "2..1024"},
      {"unknown-choice", R"({"cloths": [{"solver": {"integrator": "rk4"}}]})",
       "cloths[0].solver.integrator", "\"implicit\" or \"explicit\""},
      {"unknown-bend-model", R"({"cloths": [{"material": {"bendModel": "cubic"}}]})",
       "cloths[0].material.bendModel", "\"angle\" or \"quadratic\""},
      {"comment-not-text", R"({"comment": 5})", "comment", "a string"},
      {"colour-out-of-range", R"({"bodies": [{"colour": [1, 2, 0]}]})", "bodies[0].colour",
       "[0, 1]"},
      {"missing-obj", R"({"cloths": [{"mesh": {"type": "obj", "file": "missing.obj"}}]})",
       "cloths[0].mesh.file", "missing.obj"},
      {"obj-without-file", R"({"cloths": [{"mesh": {"type": "obj"}}]})", "cloths[0].mesh.file",
       "required"},
      {"obj-without-uv", R"({"cloths": [{"mesh": {"type": "obj", "file": ")" + data +
                             R"(/no-uv.obj"}}]})",
       "cloths[0].mesh.file", "no-uv.obj:10"},
      {"obj-non-manifold", R"({"cloths": [{"mesh": {"type": "obj", "file": ")" + data +
                               R"(/non-manifold.obj"}}]})",
       "cloths[0].mesh.file", "manifold"},
      {"obj-degenerate", R"({"cloths": [{"mesh": {"type": "obj", "file": ")" + data +
                             R"(/degenerate.obj"}}]})",
       "cloths[0].mesh.file", "degenerate.obj:11"},
      {"obj-bad-index", R"({"bodies": [{"shape": {"type": "mesh", "file": ")" + data +
                            R"(/bad-index.obj"}}]})",
       "bodies[0].shape.file", "vertex numbers in 1..3, got 9"},
      {"pin-out-of-range", R"({"cloths": [{"mesh": {"resolution": 4}, "pins": [0, 16]}]})",
       "cloths[0].pins[1]", "a particle index in 0..15, got 16"},
      {"grid-point-out-of-range",
       R"({"cloths": [{"mesh": {"resolution": 4}, "pins": [{"grid": [4, 0]}]}]})",
       "cloths[0].pins[0].grid", "0..3"},
      {"grid-selection-on-obj", R"({"cloths": [{"mesh": {"type": "obj", "file": ")" + data +
                                    R"(/quad.obj"}, "pins": [{"edge": "v0"}]}]})",
       "cloths[0].pins[0].edge", "a grid cloth"},
      {"near-nothing", R"({"cloths": [{"pins": [{"near": [5, 5, 5], "radius": 0.1}]}]})",
       "cloths[0].pins[0]", "no particle within 0.1 m"},
      {"two-kinds-of-selection", R"({"cloths": [{"pins": [{"edge": "v0", "grid": [0, 0]}]}]})",
       "cloths[0].pins[0]", "one of the keys"},
      {"held-twice",
       R"({"bodies": [{"name": "pole"}], "cloths": [{"pins": [0],
           "attachments": [{"body": "pole", "particles": [{"edge": "v0"}]}]}]})",
       "cloths[0].attachments[0].particles", "held by cloths[0].pins"},
      {"unknown-body", R"({"bodies": [{"name": "pole"}],
           "cloths": [{"attachments": [{"body": "mast", "particles": [0]}]}]})",
       "cloths[0].attachments[0].body", "one of the bodies pole, got \"mast\""},
      {"parent-later", R"({"bodies": [{"name": "arm", "parent": "torso"}, {"name": "torso"}]})",
       "bodies[0].parent", "listed before"},
      {"dynamic-parent", R"({"bodies": [{"name": "ball", "motion": "dynamic"},
           {"name": "arm", "parent": "ball"}]})",
       "bodies[1].parent", "not dynamic"},
      {"dynamic-plane", R"({"bodies": [{"shape": {"type": "plane"}, "motion": "dynamic"}]})",
       "bodies[0].motion.type", "boxes, spheres and capsules"},
      {"same-name", R"({"bodies": [{"name": "a"}, {"name": "a"}]})", "bodies[1].name",
       "no other body"},
      {"keys-not-increasing", R"({"bodies": [{"motion": {"type": "keyframed",
           "keys": [{"time": 1}, {"time": 0.5}]}}]})",
       "bodies[0].motion.keys[1].time", "a number > 1 (s, after the previous key)"},
      {"keys-missing", R"({"bodies": [{"motion": "keyframed"}]})", "bodies[0].motion",
       "\"keys\""},
      {"stop-before-start", R"({"bodies": [{"motion": {"type": "oscillate", "start": 2,
           "stop": 1}}]})",
       "bodies[0].motion.stop", "> 2"},
      {"unknown-shape-key", R"({"bodies": [{"shape": {"type": "sphere", "size": [1, 1, 1]}}]})",
       "bodies[0].shape.size", "radius"},
      {"follow-nothing", R"({"camera": {"follow": "nobody"}})", "camera.follow", "a body"},
      {"cloths-not-a-list", R"({"cloths": {}})", "cloths", "an array"},
  };
  for (const Case& c : cases) {
    SECTION(c.file) {
      const std::string message =
          failureAt(folder.write(std::string(c.file) + ".json", c.text), c.keyPath);
      CHECK_THAT(message, Contains(c.alsoSays));
    }
  }
}

TEST_CASE("a scene file that is not there, not JSON or not an object is refused", "[scene_file]") {
  const testing::ScratchFolder folder("unreadable");
  CHECK_THROWS_WITH(engine::loadSceneFile(folder.path() / "absent.json"),
                    Contains("absent.json: expected an existing scene file"));
  try {
    engine::loadSceneFile(folder.write("syntax.json", "{\n  \"frames\": 10,,\n}"));
    FAIL("no error");
  } catch (const SceneFileError& e) {
    CHECK(e.line() == 2);
    CHECK(e.column() == 16);
    CHECK_THAT(e.what(), Contains("syntax.json:2:16: expected valid JSON, got "));
  }
  CHECK_THROWS_WITH(engine::loadSceneFile(folder.write("list.json", "[]")),
                    Contains("list.json: expected an object ({...}), got []"));
  CHECK_THROWS_AS(engine::loadSceneFile(folder.write("empty.json", "")), SceneFileError);
}

TEST_CASE("an OBJ path is found beside the scene file or in an assets folder above it",
          "[scene_file]") {
  const engine::SceneDescription scene =
      engine::loadSceneFile(dataFolder() / "project" / "scenes" / "uses-assets.json");
  REQUIRE(scene.cloths.size() == 1);
  CHECK(scene.cloths[0].mesh.obj.file.filename() == "patch.obj");
  CHECK(scene.cloths[0].mesh.obj.file.parent_path().filename() == "meshes");
}

TEST_CASE("truncated and corrupted scene files load or throw SceneFileError, nothing else",
          "[scene_file]") {
  const testing::ScratchFolder folder("fuzz");
  std::filesystem::copy_file(dataFolder() / "quad.obj", folder.path() / "quad.obj");
  std::ifstream stream(dataFolder() / "full.json", std::ios::binary);
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  const std::string valid = buffer.str();
  std::vector<std::string> variants;
  for (std::size_t length = 0; length < valid.size(); length += 7)
    variants.push_back(valid.substr(0, length));
  std::mt19937 random(20240611u);
  std::uniform_int_distribution<std::size_t> position(0, valid.size() - 1);
  std::uniform_int_distribution<int> bit(0, 7);
  for (int k = 0; k < 300; ++k) {
    std::string corrupted = valid;
    for (int flips = 0; flips <= k % 3; ++flips)
      corrupted[position(random)] ^= static_cast<char>(1 << bit(random));
    variants.push_back(corrupted);
  }
  int loaded = 0, refused = 0;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const std::filesystem::path file = folder.write("variant.json", variants[k]);
    try {
      engine::loadSceneFile(file);
      ++loaded;
    } catch (const SceneFileError& e) {
      ++refused;
    } catch (const std::exception& e) {
      FAIL("variant " << k << " threw something else: " << e.what());
    }
  }
  INFO(loaded << " loaded, " << refused << " refused");
  CHECK(refused > static_cast<int>(variants.size()) / 2);
  CHECK(loaded + refused == static_cast<int>(variants.size()));
}
