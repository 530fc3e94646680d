#pragma once
// A snapshot of a running scene, taken between frames, written to a file and loaded into a
// freshly built copy of the same scene (the same built-in scene with the same options, or the
// same scene file), after which the run continues bit for bit as if it had never been
// interrupted. One exception, below: dynamic bodies whose Bullet pairs form or part after the
// load continue closely, not bit for bit.
//
//   saveSnapshot(scene, "run/snapshot_0030.lss");    // after frame 30
//   engine::Scene fresh = build(sameOptions);
//   loadSnapshot(fresh, "run/snapshot_0030.lss");    // the next tick is frame 31
//
// What a snapshot holds, and why that is all the future depends on:
//   - the frame loop's frame count (time is frame x period);
//   - per cloth component, the cloth's snapshot (cloth_snapshot.h) and its budget counts;
//   - the world's time, kept rather than recomputed: the world holds (N - 1) x period + period
//     after frame N, which can differ from N x period in its last bit;
//   - per body, Bullet's own state: transform, interpolation transform and velocities, linear
//     and angular velocity, activation state and deactivation timer (the sleeping rule), hit
//     fraction. On loading only the dynamic bodies take it: a static body never moves, and a
//     kinematic body is put on its path at the world's time (its velocities are set from the
//     path at every frame start). A dynamic body's inverse inertia in world axes is recomputed
//     from its restored orientation, as Bullet computed it after its last step;
//   - Bullet's contact manifolds, in the dispatcher's order: the points it keeps between two
//     rigid bodies from step to step with their impulses, from which the next solve starts
//     (warm starting) and which the next collision pass refreshes rather than finds anew.
//     Without them a box resting on the ground differs by 1e-4 m/s after Bullet's first step,
//     and a sheet falling over it by 2 cm within ten frames.
// Not held, because it is rebuilt before it is read: the obstacles' per-frame copy of the bodies
// (BulletObstacles reads it at every frame start), the anchors of pins attached to bodies (set
// from the body at every frame start), the particle and triangle trees (refitted to every query,
// their findings sorted).
//
// What is not bit for bit: Bullet's broad phase (btDbvtBroadphase) keeps each body's box grown
// by a margin and moves it only when the body leaves it, and re-tests a tenth of its pairs per
// step from a cursor, so the step in which a pair of bodies that have parted is dropped, or one
// that comes near is made, depends on that history, which a snapshot does not hold. Dropping a
// pair drops its (empty) manifold, which reorders the manifolds the solver visits. So while the
// bodies keep the neighbours they had (a box resting on the ground, a box in a hammock) the run
// is bit for bit; once pairs form or part it differs by float rounding (1e-8 m) at first, and
// by as much as the scene amplifies that later (measured in tests/snapshot_test.cpp).
//
// The file (.lss): "LSSNAP", a 16-bit version (1), the payload's length in bytes (64 bits), the
// payload, and its 64-bit FNV-1a checksum. The payload holds the scene's name, the frame, the
// frame period, the world's and each body's values, the manifolds and each cloth's values in
// the order of the structs below: integers as 8, 32 or 64 bits, every real as the 8 bytes of a
// double (Bullet's floats widened, which is exact), lists with their length first, all
// little-endian as on the machines this builds for (checked at compile time), so every value
// goes back bit for bit.

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "largesteps/cloth/cloth_snapshot.h"
#include "largesteps/engine/scene.h"

namespace largesteps::engine {

// A file that cannot be read or written, is not a snapshot, is truncated or corrupted, or does
// not fit the scene it is loaded into. The message names the file and what was wrong.
class SnapshotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A rigid body's state as Bullet holds it (floats, widened to double).
struct BodySnapshot {
  std::string name;
  Motion motion = Motion::Static;
  std::array<double, 12> transform{};  // basis row by row, then the origin (m)
  std::array<double, 12> interpolationTransform{};
  std::array<double, 3> linearVelocity{};   // m/s
  std::array<double, 3> angularVelocity{};  // rad/s
  std::array<double, 3> interpolationLinearVelocity{};
  std::array<double, 3> interpolationAngularVelocity{};
  int activationState = 0;        // Bullet's ACTIVE_TAG, ISLAND_SLEEPING, ...
  double deactivationTime = 0.0;  // s below the sleeping thresholds
  double hitFraction = 1.0;
};

// One of Bullet's contact manifolds: the points (up to four) it keeps between two rigid bodies
// from one step to the next, each with the impulses that warm-start the next solve.
struct ManifoldSnapshot {
  static constexpr std::size_t kPointValues = 48;
  int body0 = -1, body1 = -1;  // PhysicsWorld indices, in the manifold's order
  // Per point, btManifoldPoint's fields in a fixed order (contact_manifolds.cpp): its seven
  // vectors as four floats each, then 14 scalars and 6 integers, all widened to double.
  std::vector<std::array<double, kPointValues>> points;
};

struct ClothComponentSnapshot {
  std::string name;
  // For checking that the snapshot fits: the cloth's asset.
  std::int64_t particleCount = 0;
  std::int64_t triangleCount = 0;
  int framesOverBudget = 0;
  bool lastFrameOverBudget = false;
  cloth::ClothSnapshot cloth;
};

struct SceneSnapshot {
  std::string sceneName;
  int frame = 0;             // frames done
  double framePeriod = 0.0;  // s
  bool hasWorld = false;
  double worldTime = 0.0;  // s, PhysicsWorld::time()
  std::vector<BodySnapshot> bodies;
  std::vector<ManifoldSnapshot> manifolds;  // in the dispatcher's order, which the solver follows
  std::vector<ClothComponentSnapshot> components;
};

// Between frames only (std::logic_error inside one). Throws SnapshotError when a Bullet contact
// point holds a contact callback's data, which a file cannot.
SceneSnapshot takeSnapshot(const Scene& scene);
// Puts the snapshot into `scene`, which must be built the same way: the same name and frame
// period, the same bodies (names and motions) and cloth components (names, particle and
// triangle counts, constraints). Throws SnapshotError saying what does not match, and then
// changes nothing.
void restoreSnapshot(Scene& scene, const SceneSnapshot& snapshot);

// The file's bytes and back; `source` names the file in the messages (SnapshotError).
std::vector<char> encodeSnapshot(const SceneSnapshot& snapshot);
SceneSnapshot decodeSnapshot(const std::vector<char>& bytes, const std::string& source);

// take + write, and read + restore; SnapshotError naming the file.
void saveSnapshot(const Scene& scene, const std::filesystem::path& path);
void loadSnapshot(Scene& scene, const std::filesystem::path& path);

}  // namespace largesteps::engine
