#include "contact_manifolds.h"

#include <btBulletDynamicsCommon.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

namespace largesteps::engine::detail {
namespace {

// Calls visit on every field of a btManifoldPoint in the snapshot's fixed order (the layout of
// ManifoldSnapshot::points): each btVector3 as its four floats (the fourth rides along in
// Bullet's SIMD arithmetic), then the scalars and integers. One list serves reading and
// writing, so the two cannot disagree.
template <class Point, class Visit>
void visitFields(Point& p, Visit&& visit) {
  for (auto* vector :
       {&p.m_localPointA, &p.m_localPointB, &p.m_positionWorldOnB, &p.m_positionWorldOnA,
        &p.m_normalWorldOnB, &p.m_lateralFrictionDir1, &p.m_lateralFrictionDir2}) {
    for (int k = 0; k < 4; ++k)
      visit(vector->m_floats[k]);
  }
  for (auto* scalar :
       {&p.m_distance1, &p.m_combinedFriction, &p.m_combinedRollingFriction,
        &p.m_combinedSpinningFriction, &p.m_combinedRestitution, &p.m_appliedImpulse, &p.m_prevRHS,
        &p.m_appliedImpulseLateral1, &p.m_appliedImpulseLateral2, &p.m_contactMotion1,
        &p.m_contactMotion2, &p.m_contactCFM, &p.m_contactERP, &p.m_frictionCFM}) {
    visit(*scalar);
  }
  for (auto* integer : {&p.m_partId0, &p.m_partId1, &p.m_index0, &p.m_index1,
                        &p.m_contactPointFlags, &p.m_lifeTime}) {
    visit(*integer);
  }
}
static_assert(ManifoldSnapshot::kPointValues == 7 * 4 + 14 + 6);

int bodyIndex(PhysicsWorld& world, const btCollisionObject* object) {
  for (int i = 0; i < world.bodyCount(); ++i) {
    if (&world.body(i) == object)
      return i;
  }
  return -1;
}

}  // namespace

std::vector<ManifoldSnapshot> takeManifolds(PhysicsWorld& world) {
  btDispatcher& dispatcher = *world.dynamicsWorld().getDispatcher();
  std::vector<ManifoldSnapshot> manifolds;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold& manifold = *dispatcher.getManifoldByIndexInternal(m);
    ManifoldSnapshot saved;
    saved.body0 = bodyIndex(world, manifold.getBody0());
    saved.body1 = bodyIndex(world, manifold.getBody1());
    if (saved.body0 < 0 || saved.body1 < 0)
      throw SnapshotError(
          "a Bullet contact manifold joins an object that is not a body of the world");
    for (int k = 0; k < manifold.getNumContacts(); ++k) {
      const btManifoldPoint& point = manifold.getContactPoint(k);
      if (point.m_userPersistentData != nullptr)
        throw SnapshotError("a Bullet contact point holds a contact callback's data");
      std::array<double, ManifoldSnapshot::kPointValues> values{};
      std::size_t next = 0;
      visitFields(point, [&](const auto& field) { values[next++] = static_cast<double>(field); });
      saved.points.push_back(values);
    }
    manifolds.push_back(std::move(saved));
  }
  return manifolds;
}

std::string manifoldProblem(const PhysicsWorld& world,
                            const std::vector<ManifoldSnapshot>& manifolds) {
  for (std::size_t m = 0; m < manifolds.size(); ++m) {
    const ManifoldSnapshot& manifold = manifolds[m];
    const std::string label = "contact manifold " + std::to_string(m);
    if (manifold.body0 < 0 || manifold.body1 < 0 || manifold.body0 >= world.bodyCount() ||
        manifold.body1 >= world.bodyCount() || manifold.body0 == manifold.body1)
      return label + " joins bodies " + std::to_string(manifold.body0) + " and " +
             std::to_string(manifold.body1) + " of " + std::to_string(world.bodyCount());
    if (manifold.points.size() > MANIFOLD_CACHE_SIZE)
      return label + " has " + std::to_string(manifold.points.size()) + " points, Bullet keeps " +
             std::to_string(MANIFOLD_CACHE_SIZE);
    for (const auto& point : manifold.points) {
      for (const double value : point) {
        if (!std::isfinite(value))
          return label + " has a non-finite value";
      }
    }
  }
  return {};
}

void restoreManifolds(PhysicsWorld& world, const std::vector<ManifoldSnapshot>& manifolds) {
  btDiscreteDynamicsWorld& dynamics = world.dynamicsWorld();
  btDispatcher& dispatcher = *dynamics.getDispatcher();
  btOverlappingPairCache& pairs = *dynamics.getBroadphase()->getOverlappingPairCache();
  // The world as built has its own manifolds (none before its first step); freeing every pair's
  // collision algorithm frees them, and the pairs themselves stay for the broad phase.
  for (int i = 0; i < world.bodyCount(); ++i) {
    if (btBroadphaseProxy* proxy = world.body(i).getBroadphaseHandle())
      pairs.cleanProxyFromPairs(proxy, &dispatcher);
  }
  if (dispatcher.getNumManifolds() != 0)
    throw std::logic_error("snapshot: Bullet kept contact manifolds that no pair owns");

  for (const ManifoldSnapshot& saved : manifolds) {
    btRigidBody& body0 = world.body(saved.body0);
    btRigidBody& body1 = world.body(saved.body1);
    btBroadphaseProxy* proxy0 = body0.getBroadphaseHandle();
    btBroadphaseProxy* proxy1 = body1.getBroadphaseHandle();
    if (proxy0 == nullptr || proxy1 == nullptr)
      throw std::logic_error("snapshot: a body with a contact manifold is not in the broad phase");
    // A pair of the snapshot's world is a pair now, whatever the boxes (the broad phase removes
    // pairs only some steps after their boxes part, so the snapshot's may no longer overlap).
    btBroadphasePair* pair = pairs.findPair(proxy0, proxy1);
    if (pair == nullptr)
      pair = pairs.addOverlappingPair(proxy0, proxy1);
    // As Bullet's near callback makes it: the algorithm of the pair's objects in the pair's order.
    const auto* object0 = static_cast<const btCollisionObject*>(pair->m_pProxy0->m_clientObject);
    const auto* object1 = static_cast<const btCollisionObject*>(pair->m_pProxy1->m_clientObject);
    btCollisionObjectWrapper wrapper0(nullptr, object0->getCollisionShape(), object0,
                                      object0->getWorldTransform(), -1, -1);
    btCollisionObjectWrapper wrapper1(nullptr, object1->getCollisionShape(), object1,
                                      object1->getWorldTransform(), -1, -1);
    const int before = dispatcher.getNumManifolds();
    pair->m_algorithm =
        dispatcher.findAlgorithm(&wrapper0, &wrapper1, nullptr, BT_CONTACT_POINT_ALGORITHMS);
    if (pair->m_algorithm != nullptr && dispatcher.getNumManifolds() == before) {
      // Some algorithms (convex-convex) make their manifold in their first narrow phase: run
      // it once; the points it finds are replaced below.
      btManifoldResult result(&wrapper0, &wrapper1);
      pair->m_algorithm->processCollision(&wrapper0, &wrapper1, dynamics.getDispatchInfo(),
                                          &result);
    }
    if (dispatcher.getNumManifolds() != before + 1)
      throw std::logic_error("snapshot: Bullet made no contact manifold for a saved one");
    btPersistentManifold& manifold = *dispatcher.getManifoldByIndexInternal(before);
    if (manifold.getBody0() != &body0 || manifold.getBody1() != &body1)
      throw std::logic_error(
          "snapshot: Bullet paired the bodies of a contact manifold the other "
          "way round");
    manifold.clearManifold();
    for (const auto& values : saved.points) {
      btManifoldPoint point;
      std::size_t next = 0;
      visitFields(point, [&](auto& field) {
        field = static_cast<std::remove_reference_t<decltype(field)>>(values[next++]);
      });
      point.m_userPersistentData = nullptr;
      manifold.addManifoldPoint(point);
    }
  }
}

}  // namespace largesteps::engine::detail
