#pragma once
// Bullet's contact manifolds in a snapshot (scene_snapshot.h): the points Bullet keeps between two
// rigid bodies from one step to the next, with the impulses that warm-start the next solve.
// Private to largesteps_engine.

#include <string>
#include <vector>

#include "largesteps/engine/scene_snapshot.h"

namespace largesteps::engine::detail {

// Every manifold of the world's dispatcher, in the dispatcher's order. Throws SnapshotError for
// a manifold with a body that is not the world's or a point with user data (a contact callback's,
// which a file cannot hold).
std::vector<ManifoldSnapshot> takeManifolds(PhysicsWorld& world);

// Empty when the manifolds can be put into `world` (bodies in range, in the order Bullet pairs
// them, at most four points each, values finite), else what is wrong.
std::string manifoldProblem(const PhysicsWorld& world,
                            const std::vector<ManifoldSnapshot>& manifolds);

// Drops every manifold of the world and makes the saved ones, in their order, each owned by the
// collision algorithm of its pair as Bullet would have made it. Call after the bodies' poses are
// restored and manifoldProblem found nothing.
void restoreManifolds(PhysicsWorld& world, const std::vector<ManifoldSnapshot>& manifolds);

}  // namespace largesteps::engine::detail
