#include "obstacles_impl.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace largesteps::bullet {

// A box widened by `amount` (m) plus float rounding of the coordinates (the tree and the
// broad phase hold float boxes).
btDbvtVolume widened(const btVector3& low, const btVector3& high, double amount) {
  const auto magnitude = [](const btVector3& v) {
    return static_cast<double>(std::max({std::abs(v.x()), std::abs(v.y()), std::abs(v.z())}));
  };
  const double size = std::min(std::max(magnitude(low), magnitude(high)), 1e12);
  const auto reach = static_cast<btScalar>(amount + 1e-6 * (1.0 + size));
  const btVector3 grow(reach, reach, reach);
  return btDbvtVolume::FromMM(low - grow, high + grow);
}

// A lower bound of a convex signed distance f along the edge from A to B = A + along, from
// its values and slopes at the ends: f lies above both end tangents.
double lowestAlong(const SurfacePoint& a, const SurfacePoint& b, const Vector3& along) {
  const double slopeA = a.normal.dot(along);  // df/ds at A, m
  const double slopeB = b.normal.dot(along);  // df/ds at B, m
  if (slopeA >= 0.0) {
    return a.distance;  // rising from A: A is the lowest
  }
  if (slopeB <= 0.0) {
    return b.distance;  // falling into B: B is the lowest
  }
  const double meet = (b.distance - slopeB - a.distance) / (slopeA - slopeB);
  return a.distance + meet * slopeA;
}

void BulletObstacles::Impl::record(Obstacle& obstacle) const {
  obstacle.framePose = detail::fromBullet(obstacle.object->getWorldTransform());
  obstacle.linearVelocity = Vector3::Zero();
  obstacle.angularVelocity = Vector3::Zero();
  if (obstacle.body != nullptr) {
    obstacle.linearVelocity = detail::fromBullet(obstacle.body->getLinearVelocity());
    obstacle.angularVelocity = detail::fromBullet(obstacle.body->getAngularVelocity());
  }
  obstacle.segmentPose = obstacle.framePose;
  obstacle.segmentVelocity = obstacle.linearVelocity;
  obstacle.segmentTime = frameTime;
  obstacle.stepLinearImpulse = Vector3::Zero();
  obstacle.stepAngularImpulse = Vector3::Zero();
  obstacle.moving = obstacle.linearVelocity.squaredNorm() > 0.0 ||
                    obstacle.angularVelocity.squaredNorm() > 0.0 ||
                    (obstacle.body != nullptr && obstacle.body->getInvMass() > 0.0f);
  // The shape may have been rescaled or edited since the last frame.
  obstacle.parts.clear();
  detail::collectParts(obstacle.object->getCollisionShape(), Pose{}, obstacle.parts);
  obstacle.hasSegmentParts =
      std::any_of(obstacle.parts.begin(), obstacle.parts.end(),
                  [](const detail::ShapePart& part) { return detail::hasSegmentQuery(part.kind); });
}

const BulletObstacles::Impl::Obstacle& BulletObstacles::Impl::checked(int obstacle) const {
  if (obstacle < 0 || obstacle >= static_cast<int>(obstacles.size())) {
    throw std::out_of_range("no obstacle " + std::to_string(obstacle) + " (there are " +
                            std::to_string(obstacles.size()) + ")");
  }
  return obstacles[static_cast<std::size_t>(obstacle)];
}

Pose BulletObstacles::Impl::poseAt(const Obstacle& obstacle, double time) const {
  const double elapsed = time - obstacle.segmentTime;
  Pose pose = obstacle.segmentPose;
  pose.translation += elapsed * obstacle.linearVelocity;
  const double rate = obstacle.angularVelocity.norm();
  if (rate > 0.0 && elapsed != 0.0) {
    pose.rotation =
        Eigen::AngleAxisd(rate * elapsed, obstacle.angularVelocity / rate).toRotationMatrix() *
        pose.rotation;
  }
  return pose;
}

void BulletObstacles::Impl::place(int index, double time, Placed& placed) const {
  const Obstacle& obstacle = obstacles[static_cast<std::size_t>(index)];
  placed.obstacle = &obstacle;
  placed.index = index;
  placed.pose = poseAt(obstacle, time);
  placed.partPoses.clear();
  for (const auto& part : obstacle.parts) {
    placed.partPoses.push_back(placed.pose * part.placement);
  }
}

bool BulletObstacles::Impl::nearest(const Placed& placed, const Vector3& point, double range,
                                    SurfacePoint& result) {
  const auto& parts = placed.obstacle->parts;
  if (parts.size() == 1 && !std::isfinite(result.distance)) {  // no candidate to beat
    return detail::pointDistance(parts[0], placed.partPoses[0], point, range, result);
  }
  bool found = false;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    SurfacePoint candidate;
    if (detail::pointDistance(parts[k], placed.partPoses[k], point, range, candidate) &&
        candidate.distance < result.distance) {
      result = candidate;
      found = true;
    }
  }
  return found;
}

btDbvtVolume BulletObstacles::Impl::box(const Placed& placed, double reach,
                                        const btDbvtVolume& cloth) const {
  const Obstacle& obstacle = *placed.obstacle;
  if (obstacle.parts.size() == 1 && obstacle.parts[0].kind == detail::ShapeKind::plane) {
    const auto& part = obstacle.parts[0];
    const Pose& pose = placed.partPoses[0];
    const Vector3 normal = pose.rotation * part.planeNormal;
    const double offset = part.planeConstant + normal.dot(pose.translation);
    btVector3 low = cloth.Mins();
    btVector3 high = cloth.Maxs();
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(normal[axis]) < 1.0 - 1e-12) {
        continue;
      }
      // normal[axis] * x[axis] - offset < reach
      const double limit = normal[axis] > 0.0 ? offset + reach : -(offset + reach);
      if (normal[axis] > 0.0) {
        high[axis] = std::min(high[axis], static_cast<btScalar>(limit));
      } else {
        low[axis] = std::max(low[axis], static_cast<btScalar>(limit));
      }
    }
    return widened(low, high, 0.0);
  }
  btVector3 low;
  btVector3 high;
  obstacle.object->getCollisionShape()->getAabb(detail::toBullet(placed.pose), low, high);
  return widened(low, high, reach);
}

void BulletObstacles::Impl::nearCloth(const btDbvtVolume& cloth, double reach) {
  nearObstacles.clear();
  struct Collector final : btBroadphaseAabbCallback {
    const std::unordered_map<const btCollisionObject*, int>* indices = nullptr;
    std::vector<int>* found = nullptr;
    bool process(const btBroadphaseProxy* proxy) override {
      const auto entry =
          indices->find(static_cast<const btCollisionObject*>(proxy->m_clientObject));
      if (entry != indices->end()) {
        found->push_back(entry->second);
      }
      return true;
    }
  } collector;
  collector.indices = &indexOf;
  collector.found = &nearObstacles;
  if (btBroadphaseInterface* broadphase = world.getBroadphase()) {
    const btDbvtVolume area = widened(cloth.Mins(), cloth.Maxs(), reach);
    broadphase->aabbTest(area.Mins(), area.Maxs(), collector);
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (obstacles[i].moving || obstacles[i].object->getBroadphaseHandle() == nullptr) {
      nearObstacles.push_back(static_cast<int>(i));
    }
  }
  std::sort(nearObstacles.begin(), nearObstacles.end());
  nearObstacles.erase(std::unique(nearObstacles.begin(), nearObstacles.end()), nearObstacles.end());
}

detail::ParticleTree& BulletObstacles::Impl::treeFor(const cloth::ClothAsset* asset,
                                                     const Vector& positions) {
  const auto count = static_cast<Index>(positions.size() / 3);
  if (positions.size() % 3 != 0 || (asset != nullptr && count != asset->particleCount())) {
    throw std::invalid_argument("positions must hold 3 entries per particle of the cloth");
  }
  detail::ParticleTree* chosen = nullptr;
  for (auto& tree : trees) {
    const bool fits = asset != nullptr ? tree->builtFor(*asset) : tree->particleCount() == count;
    if (fits && (chosen == nullptr || tree->lastUse > chosen->lastUse)) {
      chosen = tree.get();
    }
  }
  if (chosen == nullptr) {
    auto fresh = std::make_unique<detail::ParticleTree>(asset, positions);
    chosen = fresh.get();
    const auto stale = std::find_if(trees.begin(), trees.end(), [asset](const auto& tree) {
      return asset != nullptr && tree->asset() == asset;
    });
    if (stale != trees.end()) {
      *stale = std::move(fresh);
    } else if (trees.size() < treeCacheSize) {
      trees.push_back(std::move(fresh));
    } else {
      *std::min_element(trees.begin(), trees.end(), [](const auto& a, const auto& b) {
        return a->lastUse < b->lastUse;
      }) = std::move(fresh);
    }
  }
  chosen->lastUse = ++useCounter;
  chosen->refit(positions);
  const auto particles = static_cast<std::size_t>(count);
  if (bestDistance.size() < particles) {
    bestDistance.resize(particles);
    bestContact.resize(particles);
    particleStamp.resize(particles, 0);
    particleSurface.resize(particles);
  }
  std::fill_n(bestDistance.begin(), particles, infinity);
  if (edgeStamp.size() < chosen->edges().size()) {
    edgeStamp.resize(chosen->edges().size(), 0);
    edgeCounted.resize(chosen->edges().size(), 0);
  }
  return *chosen;
}

unsigned BulletObstacles::Impl::nextStamp() {
  if (++stamp == 0) {  // wrapped: forget every old mark
    std::fill(particleStamp.begin(), particleStamp.end(), 0u);
    std::fill(edgeStamp.begin(), edgeStamp.end(), 0u);
    std::fill(edgeCounted.begin(), edgeCounted.end(), 0u);
    stamp = 1;
  }
  return stamp;
}

cloth::ObstacleContact BulletObstacles::Impl::contact(const Placed& placed, Index particle,
                                                      const SurfacePoint& surface) const {
  cloth::ObstacleContact result;
  result.particle = particle;
  result.normal = surface.normal;
  result.point = surface.point;
  result.surfaceVelocity = placed.surfaceVelocity(surface.point);
  result.distance = surface.distance;
  result.thickness = placed.obstacle->properties.thickness;
  result.friction = static_cast<double>(placed.obstacle->object->getFriction());
  result.obstacle = placed.index;
  result.pushesObstacle = placed.obstacle->pushed();
  return result;
}

const SurfacePoint& BulletObstacles::Impl::particleNearest(const Placed& placed,
                                                           const Vector& positions, Index particle,
                                                           double range) {
  const auto i = static_cast<std::size_t>(particle);
  if (particleStamp[i] != stamp) {
    particleStamp[i] = stamp;
    particleSurface[i] = SurfacePoint{};
    nearest(placed, particlePosition(positions, particle), range, particleSurface[i]);
  }
  return particleSurface[i];
}

// A spring where an obstacle's feature lies closer to the middle of the edge a-b than to
// either end. The signed distance f(s) of a convex part along the edge is convex, so that needs
// its slope negative at a and positive at b; and f is above both end tangents, so where those
// meet bounds the minimum from below, which skips most edges without a segment query.
void BulletObstacles::Impl::edgeSpring(const Placed& placed, const Vector& positions, Index a,
                                       Index b, double range,
                                       std::vector<cloth::ContactSpring>& springs) {
  const Obstacle& obstacle = *placed.obstacle;
  const double thickness = obstacle.properties.thickness;
  const double dip = springMinimumDip * thickness;  // m
  const SurfacePoint& endA = particleNearest(placed, positions, a, range);
  const SurfacePoint& endB = particleNearest(placed, positions, b, range);
  const Vector3 xa = particlePosition(positions, a);
  const Vector3 along = particlePosition(positions, b) - xa;
  const bool single = obstacle.parts.size() == 1;
  if (single && !(endA.normal.dot(along) < 0.0 && endB.normal.dot(along) > 0.0)) {
    return;
  }
  detail::SegmentPoint best;
  for (std::size_t k = 0; k < obstacle.parts.size(); ++k) {
    const auto& part = obstacle.parts[k];
    if (!detail::hasSegmentQuery(part.kind)) {
      continue;
    }
    SurfacePoint ownA;
    SurfacePoint ownB;
    if (!single &&
        !(detail::pointDistance(part, placed.partPoses[k], xa, infinity, ownA) &&
          detail::pointDistance(part, placed.partPoses[k], xa + along, infinity, ownB))) {
      continue;
    }
    const SurfacePoint& partA = single ? endA : ownA;
    const SurfacePoint& partB = single ? endB : ownB;
    if (!(partA.normal.dot(along) < 0.0 && partB.normal.dot(along) > 0.0)) {
      continue;
    }
    const double lowest = lowestAlong(partA, partB, along);  // m, below f on the whole edge
    if (lowest >= thickness + 1e-9 ||
        lowest >= std::min(endA.distance, endB.distance) - dip + 1e-9) {
      continue;
    }
    detail::SegmentPoint candidate;
    if (detail::segmentDistance(part, placed.partPoses[k], xa, xa + along, candidate) &&
        candidate.surface.distance < best.surface.distance) {
      best = candidate;
    }
  }
  const double gap = best.surface.distance;
  // Where the particles' own contacts hold the edge well enough, no spring: its nearest point
  // near an end, or an end about as near as the edge. An edge inside the shape is held all the
  // same: from a particle on a blade's 2 mm rim, the edge down the side clipped the rim's far
  // corner by 0.7 mm (at s = 0.95), and nothing pushed it out.
  const bool heldByEnds = !(best.s > springEdgeMargin && best.s < 1.0 - springEdgeMargin &&
                            endA.distance > gap + dip && endB.distance > gap + dip);
  if (!(gap < thickness) || (heldByEnds && !(gap < 0.0))) {
    return;
  }
  cloth::ContactSpring spring;
  spring.count = 2;
  spring.particles = {a, b, 0, 0};
  spring.weights = {1.0 - best.s, best.s, 0.0, 0.0};
  spring.normal = best.surface.normal;
  spring.gap = gap;
  spring.rest = thickness;
  spring.obstacleVelocity = placed.surfaceVelocity(best.surface.point);
  // Friction where the spring carries the edge alone, its particles not in contact themselves
  // (their own contacts' Coulomb friction holds them; a second, viscous one beside it kept a sheet
  // draped on a sphere moving at 16 mm/s).
  // Nor on a moving body: a bound from the last step's load dragged the swept sheet to 12.6%
  // strain.
  const bool alone = !(endA.distance < range) && !(endB.distance < range);
  spring.friction =
      !obstacle.moving && alone ? static_cast<double>(obstacle.object->getFriction()) : 0.0;
  spring.obstacle = placed.index;
  spring.stiff = true;
  spring.pushesObstacle = obstacle.pushed();
  springs.push_back(spring);
}

void BulletObstacles::Impl::collectFacePoints(const Placed& placed, double longestEdge) {
  facePoints.clear();
  const auto& parts = placed.obstacle->parts;
  for (std::size_t k = 0; k < parts.size(); ++k)
    detail::facePoints(parts[k], placed.partPoses[k], longestEdge,
                       placed.obstacle->properties.thickness, facePoints);
}

void BulletObstacles::Impl::trianglesNear(detail::ParticleTree& tree, const Vector3& point,
                                          double reach) {
  const btVector3 centre = detail::toBullet(point);
  faceParticles.clear();
  tree.query(widened(centre, centre, reach), faceParticles);
  nearTriangles.clear();
  for (const Index particle : faceParticles)
    nearTriangles.insert(nearTriangles.end(), tree.trianglesBegin(particle),
                         tree.trianglesEnd(particle));
  std::sort(nearTriangles.begin(), nearTriangles.end());
  nearTriangles.erase(std::unique(nearTriangles.begin(), nearTriangles.end()),
                      nearTriangles.end());
}

void BulletObstacles::Impl::faceSprings(const Placed& placed, detail::ParticleTree& tree,
                                        const Vector& positions, double longestEdge, double range,
                                        std::vector<cloth::ContactSpring>& springs) {
  collectFacePoints(placed, longestEdge);
  const Obstacle& obstacle = *placed.obstacle;
  const double thickness = obstacle.properties.thickness;
  const double dip = springMinimumDip * thickness;  // m
  for (const detail::FacePoint& point : facePoints) {
    // Round points (a small sphere, a rod's end), and the corners of a body the cloth pushes.
    // A still box's corners hold no triangle: springs from them tore the tablecloth at the
    // table's corners (a push on the one free particle of a triangle lying over the corner,
    // 130% strain at any step size) and, held only where all three particles were free, still
    // tripled its steps (README, "Contact"). A pushed box's corners do: in the hammock a box's
    // bottom corner crept through a triangle whose particles were all clear of the box, and
    // every step of it was halved (the 10 kg box took 95 steps a frame, 48 with these springs).
    if (!(point.radius > 0.0) && !obstacle.pushed())
      continue;
    trianglesNear(tree, point.point, point.radius + thickness + longestEdge);
    for (const Index t : nearTriangles) {
      const auto& corners = tree.triangle(t);
      detail::FaceContact face;
      if (!detail::faceContact(point, particlePosition(positions, corners[0]),
                               particlePosition(positions, corners[1]),
                               particlePosition(positions, corners[2]), springEdgeMargin, face) ||
          !(face.gap < thickness))
        continue;
      const bool held = std::any_of(corners.begin(), corners.end(), [&](Index corner) {
        return !(particleNearest(placed, positions, corner, range).distance > face.gap + dip);
      });
      if (held)
        continue;
      cloth::ContactSpring spring;
      spring.count = 3;
      spring.particles = {corners[0], corners[1], corners[2], 0};
      spring.weights = {face.weights[0], face.weights[1], face.weights[2], 0.0};
      spring.normal = face.normal;
      spring.gap = face.gap;
      spring.rest = thickness;
      spring.obstacleVelocity = placed.surfaceVelocity(point.point + point.radius * face.normal);
      spring.friction = !obstacle.moving ? static_cast<double>(obstacle.object->getFriction()) : 0.0;
      spring.obstacle = placed.index;
      spring.stiff = true;
      spring.pushesObstacle = obstacle.pushed();
      springs.push_back(spring);
    }
  }
}

}  // namespace largesteps::bullet
