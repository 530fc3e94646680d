// Snapshots (engine/scene_snapshot.h, cloth/cloth_snapshot.h): a run that is saved after N
// frames, loaded into a freshly built copy of its scene and continued for M frames gives the
// same bits, frame by frame, as the run that was never interrupted: every cloth's positions and
// velocities, every body's Bullet pose and velocities, and every count of the frame's profile
// (memcmp and ==, not approximately). Then the files: a truncated or corrupted file, or one of
// another scene, is refused with a message naming the file and what is wrong.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "largesteps/engine/scene_builder.h"
#include "largesteps/engine/scene_file.h"
#include "largesteps/engine/scene_snapshot.h"
#include "scene_test_support.h"
#include "scenes/contact_scenes.h"
#include "snapshot_scenes.h"

namespace {

using namespace largesteps;
using Builder = std::function<engine::Scene()>;

// What one frame leaves that a continued run must reproduce.
struct FrameResult {
  std::vector<cloth::Vector> positions, velocities;  // per cloth
  std::vector<std::array<float, 18>> bodies;         // per body: basis, origin, v, w (Bullet's)
  std::vector<double> counts;                        // the profile, times left out
};

bool sameBits(const cloth::Vector& a, const cloth::Vector& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

FrameResult frameResult(const engine::Scene& scene, const engine::FrameRecord& record) {
  FrameResult result;
  for (const auto& component : scene.loop->components()) {
    result.positions.push_back(component->cloth().state().positions);
    result.velocities.push_back(component->cloth().state().velocities);
  }
  if (scene.world != nullptr) {
    for (int i = 0; i < scene.world->bodyCount(); ++i) {
      const btRigidBody& body = scene.world->body(i);
      std::array<float, 18> values{};
      for (int k = 0; k < 9; ++k)
        values[k] = body.getWorldTransform().getBasis()[k / 3][k % 3];
      for (int k = 0; k < 3; ++k) {
        values[9 + k] = body.getWorldTransform().getOrigin()[k];
        values[12 + k] = body.getLinearVelocity()[k];
        values[15 + k] = body.getAngularVelocity()[k];
      }
      result.bodies.push_back(values);
    }
  }
  for (const engine::ComponentFrame& frame : record.components) {
    const cloth::FrameProfile& p = frame.profile;
    result.counts.insert(result.counts.end(),
                         {double(record.frame), record.time, double(p.steps), double(p.rejected),
                          double(p.stepsAtFloor), double(p.failed), double(p.cgIterations),
                          p.cgResidualMax, double(p.crossingRejections), double(p.contacts),
                          double(p.selfContacts), double(p.edgeContacts), double(p.penetrations),
                          p.smallestStep, p.maxStrain, double(frame.overBudget)});
  }
  return result;
}

std::vector<FrameResult> runRecording(engine::Scene& scene, int frames) {
  std::vector<FrameResult> results;
  for (int k = 0; k < frames; ++k) {
    const engine::FrameRecord record = scene.loop->tick();
    results.push_back(frameResult(scene, record));
  }
  return results;
}

void requireSameBits(const std::vector<FrameResult>& expected,
                     const std::vector<FrameResult>& got) {
  REQUIRE(got.size() == expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    INFO("frame " << k + 1 << " after the snapshot");
    const FrameResult& e = expected[k];
    const FrameResult& g = got[k];
    REQUIRE(g.positions.size() == e.positions.size());
    for (std::size_t c = 0; c < e.positions.size(); ++c) {
      REQUIRE(sameBits(g.positions[c], e.positions[c]));
      REQUIRE(sameBits(g.velocities[c], e.velocities[c]));
    }
    REQUIRE(g.bodies == e.bodies);
    REQUIRE(g.counts.size() == e.counts.size());
    REQUIRE(std::memcmp(g.counts.data(), e.counts.data(), sizeof(double) * e.counts.size()) == 0);
  }
}

std::filesystem::path snapshotPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("largesteps_snapshot_test_" + name + ".lss");
}

// Where the profile's counts are in FrameResult::counts (frameResult).
enum Count : std::size_t {
  kSteps = 2,
  kRejected = 3,
  kContacts = 9,
  kSelfContacts = 10,
  kEdgeContacts = 11
};

double largestCount(const std::vector<FrameResult>& frames, Count count) {
  double largest = 0.0;
  for (const FrameResult& frame : frames)
    largest = std::max(largest, frame.counts[count]);
  return largest;
}

struct Continued {
  engine::SceneSnapshot snapshot;
  std::vector<FrameResult> frames;  // after the snapshot, the same in both runs
};

// Runs `before` frames, saves, runs `after` more; builds the scene afresh, loads, runs `after`:
// both must give the same bits. Returns the snapshot and the frames for the caller's checks.
Continued requireContinuesExactly(const Builder& build, int before, int after,
                                  const std::string& name) {
  engine::Scene original = build();
  testing::runFrames(original, before);
  const std::filesystem::path file = snapshotPath(name);
  engine::saveSnapshot(original, file);
  const engine::SceneSnapshot snapshot = engine::takeSnapshot(original);
  // The file's bytes decode to what encodes to the same bytes.
  const std::vector<char> bytes = engine::encodeSnapshot(snapshot);
  REQUIRE(engine::encodeSnapshot(engine::decodeSnapshot(bytes, "memory")) == bytes);
  const std::vector<FrameResult> expected = runRecording(original, after);

  engine::Scene resumed = build();
  engine::loadSnapshot(resumed, file);
  std::filesystem::remove(file);
  REQUIRE(resumed.loop->frame() == before);
  requireSameBits(expected, runRecording(resumed, after));
  return {snapshot, expected};
}

samples::SceneOptions options(int resolution) {
  samples::SceneOptions o;
  o.resolution = resolution;
  o.cloth.threads = 1;
  return o;
}

int remembered(const std::vector<char>& flags) {
  return static_cast<int>(std::count(flags.begin(), flags.end(), char{1}));
}

std::size_t manifoldPoints(const engine::SceneSnapshot& snapshot) {
  std::size_t points = 0;
  for (const engine::ManifoldSnapshot& manifold : snapshot.manifolds)
    points += manifold.points.size();
  return points;
}

// Largest difference (m) of the cloths' positions and of the bodies' origins between two frames.
std::pair<double, double> positionDifference(const FrameResult& a, const FrameResult& b) {
  double cloth = 0.0, bodies = 0.0;
  for (std::size_t c = 0; c < a.positions.size(); ++c)
    cloth = std::max(cloth, (a.positions[c] - b.positions[c]).cwiseAbs().maxCoeff());
  for (std::size_t i = 0; i < a.bodies.size(); ++i) {
    for (std::size_t k = 9; k < 12; ++k)
      bodies = std::max(bodies, double(std::abs(a.bodies[i][k] - b.bodies[i][k])));
  }
  return {cloth, bodies};
}

}  // namespace

TEST_CASE("a hanging sheet continues bit for bit from a snapshot", "[snapshot]") {
  const auto [snapshot, frames] = requireContinuesExactly(
      [] { return samples::buildHangingSheet(options(16)); }, 10, 10, "hanging_sheet");
  // No contact: the stage never ran, its memory is empty and stays so.
  CHECK(snapshot.components.front().cloth.contact.released.empty());
  CHECK_FALSE(snapshot.hasWorld);
}

TEST_CASE("a drape over a sphere continues bit for bit, contacts and friction included",
          "[snapshot][contact]") {
  const auto [snapshot, frames] = requireContinuesExactly(
      [] { return samples::buildDrapeSphere(options(16)); }, 15, 10, "drape_sphere");
  // Taken while the sheet lies on the sphere: contacts sticking, sliding and released (9, 7 and
  // 5 of them), so every part of the contact memory is at work.
  const cloth::ContactMemory& memory = snapshot.components.front().cloth.contact;
  CHECK(remembered(memory.wasContact) > 0);
  CHECK(remembered(memory.sliding) > 0);
  CHECK(remembered(memory.released) > 0);
}

TEST_CASE("a kinematic box sweeping through a sheet continues bit for bit", "[snapshot][contact]") {
  const auto [snapshot, frames] =
      requireContinuesExactly([] { return samples::buildSweep(options(16)); }, 3, 6, "sweep");
  // The box's edges hold the sheet with edge springs, and the stepper halves and grows its step
  // (8 steps and 5 rejections in a frame): the stepper's size and count carry over.
  CHECK(largestCount(frames, kEdgeContacts) > 0);
  CHECK(largestCount(frames, kRejected) > 0);
  CHECK(remembered(snapshot.components.front().cloth.contact.wasContact) > 0);
}

TEST_CASE("a sheet folding onto itself continues bit for bit (self-contact)",
          "[snapshot][contact]") {
  const auto [snapshot, frames] =
      requireContinuesExactly([] { return samples::buildFold(options(16)); }, 10, 6, "fold");
  // The layers touch (about 200 cloth-cloth springs), which the side reference decides.
  CHECK(largestCount(frames, kSelfContacts) > 0);
  CHECK_FALSE(snapshot.components.front().cloth.contact.sideReference.size() == 0);
}

TEST_CASE("scene files with pins on moving bodies and gusty wind continue bit for bit",
          "[snapshot][file]") {
  // The cape hangs from a walking character's torso (kinematic, the pins attached to it) and
  // touches its legs; the flag flies from a pole in a gusty wind that varies in time.
  for (const char* name : {"cape", "flag"}) {
    DYNAMIC_SECTION(name) {
      const auto build = [name] {
        return engine::buildScene(engine::loadSceneFile(std::string(LARGESTEPS_SOURCE_DIR) +
                                                        "/samples/" + name + "/" + name + ".json"));
      };
      const auto [snapshot, frames] = requireContinuesExactly(build, 12, 6, name);
      CHECK(snapshot.components.front().cloth.constraints.size() > 0);
    }
  }
}

TEST_CASE("a box dropped into a hammock continues bit for bit", "[snapshot][dynamic]") {
  // The box is a dynamic Bullet body pushed by the cloth, and it touches no other rigid body: its
  // btRigidBody state is all Bullet carries.
  const auto [snapshot, frames] =
      requireContinuesExactly([] { return samples::buildHammock(options(16)); }, 10, 10, "hammock");
  CHECK(manifoldPoints(snapshot) == 0);
  CHECK(largestCount(frames, kContacts) > 0);
}

TEST_CASE("a dynamic box resting on the ground continues bit for bit", "[snapshot][dynamic]") {
  // Bullet's contact points between box and ground, with their warm-start impulses, go into the
  // snapshot; without them the run differs from the first step Bullet takes (control below).
  const auto [snapshot, frames] =
      requireContinuesExactly(testing::buildBoxOnGround, 8, 10, "box_on_ground");
  REQUIRE(manifoldPoints(snapshot) == 4);

  engine::Scene original = testing::buildBoxOnGround();
  testing::runFrames(original, 8);
  engine::SceneSnapshot withoutContacts = engine::takeSnapshot(original);
  const std::vector<FrameResult> expected = runRecording(original, 2);
  withoutContacts.manifolds.clear();
  engine::Scene resumed = testing::buildBoxOnGround();
  engine::restoreSnapshot(resumed, withoutContacts);
  const std::vector<FrameResult> got = runRecording(resumed, 2);
  // The cloth's first frame is stepped against the bodies' restored frame-start state, before
  // Bullet steps; Bullet's step then differs.
  CHECK(sameBits(got[0].positions.front(), expected[0].positions.front()));
  CHECK(got[0].bodies != expected[0].bodies);
}

TEST_CASE("rigid bodies whose Bullet pairs form and part continue closely, not bit for bit",
          "[snapshot][dynamic]") {
  // What a snapshot cannot hold: Bullet's broad phase (btDbvtBroadphase) keeps each body's box
  // grown by a margin and refits it only when the body leaves it, and re-tests a tenth of its
  // pairs per step from a cursor, so when a pair that has parted is dropped (and its empty
  // manifold with it, which reorders the manifolds the solver visits) depends on its history.
  // Measured here (snapshot after frame 5): the first two frames after the load are the same
  // bits; from the third the bodies differ by 3e-6 m (float rounding, amplified by the cloth's
  // contacts), 2.7e-5 m by the fifth, and in the sixth the cloth lying on them by 0.3 mm, 1.8 mm
  // in the eighth. (Before the springs on pushed bodies closed their shortfall at a bounded
  // speed, ContactSettings::maxPushSpeed, the bodies stayed within 1.2e-5 m for seven frames.) The
  // check covers the first four.
  engine::Scene original = testing::buildStack();
  testing::runFrames(original, 5);
  const engine::SceneSnapshot snapshot = engine::takeSnapshot(original);
  const std::vector<FrameResult> expected = runRecording(original, 4);
  engine::Scene resumed = testing::buildStack();
  engine::restoreSnapshot(resumed, snapshot);
  const std::vector<FrameResult> got = runRecording(resumed, 4);
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto [cloth, bodies] = positionDifference(got[k], expected[k]);
    INFO("frame +" << k + 1 << ": cloth " << cloth << " m, bodies " << bodies << " m");
    CHECK(cloth <= 2e-5);
    CHECK(bodies <= 2e-5);
  }
}

TEST_CASE("without its contact memory a drape does not continue the same", "[snapshot][contact]") {
  // The control of the tests above: what the contact stage remembers does change the future, so
  // a snapshot of the cloth's state alone would not be enough.
  engine::Scene original = samples::buildDrapeSphere(options(16));
  testing::runFrames(original, 8);
  engine::SceneSnapshot snapshot = engine::takeSnapshot(original);
  const std::vector<FrameResult> expected = runRecording(original, 4);
  snapshot.components.front().cloth.contact = cloth::ContactMemory{};
  engine::Scene resumed = samples::buildDrapeSphere(options(16));
  engine::restoreSnapshot(resumed, snapshot);
  const std::vector<FrameResult> got = runRecording(resumed, 4);
  CHECK_FALSE(sameBits(got.back().positions.front(), expected.back().positions.front()));
}
