#include "largesteps/cloth_bullet/bullet_obstacles.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

#include "largesteps/cloth/continuous_collision.h"
#include "obstacles_impl.h"
#include "swept_features.h"

namespace largesteps::bullet {
namespace {

// The matrix of d x: crossMatrix(d) v = d x v.
cloth::Matrix3 crossMatrix(const cloth::Vector3& d) {
  cloth::Matrix3 result;
  result << 0.0, -d.z(), d.y(), d.z(), 0.0, -d.x(), -d.y(), d.x(), 0.0;
  return result;
}

}  // namespace

BulletObstacles::BulletObstacles(btCollisionWorld& world) : impl_(std::make_unique<Impl>(world)) {}

BulletObstacles::~BulletObstacles() = default;

int BulletObstacles::add(btCollisionObject* object, const ObstacleProperties& properties) {
  if (object == nullptr) {
    throw std::invalid_argument("an obstacle needs a collision object");
  }
  if (!(std::isfinite(properties.thickness) && properties.thickness > 0.0)) {
    throw std::invalid_argument("an obstacle's thickness must be a positive finite number of " +
                                std::string("metres, got ") + std::to_string(properties.thickness));
  }
  if (impl_->indexOf.count(object) != 0) {
    throw std::invalid_argument("this collision object is already an obstacle");
  }
  Impl::Obstacle obstacle;
  obstacle.object = object;
  obstacle.body = btRigidBody::upcast(object);
  obstacle.properties = properties;
  impl_->record(obstacle);
  const int index = static_cast<int>(impl_->obstacles.size());
  impl_->obstacles.push_back(std::move(obstacle));
  impl_->indexOf.emplace(object, index);
  impl_->largestThickness = std::max(impl_->largestThickness, properties.thickness);
  return index;
}

int BulletObstacles::obstacleCount() const {
  return static_cast<int>(impl_->obstacles.size());
}

btCollisionObject* BulletObstacles::object(int obstacle) const {
  return impl_->checked(obstacle).object;
}

void BulletObstacles::beginFrame(double time) {
  impl_->frameTime = time;
  for (auto& obstacle : impl_->obstacles) {
    impl_->record(obstacle);
  }
}

void BulletObstacles::applyImpulses(double share) {
  for (auto& obstacle : impl_->obstacles) {
    const bool gathered =
        obstacle.linearImpulse.squaredNorm() > 0.0 || obstacle.angularImpulse.squaredNorm() > 0.0;
    if (gathered && obstacle.pushed()) {
      obstacle.body->applyCentralImpulse(detail::toBullet(share * obstacle.linearImpulse));
      obstacle.body->applyTorqueImpulse(detail::toBullet(share * obstacle.angularImpulse));
      obstacle.body->activate(true);
    }
  }
  if (share >= 1.0)
    clearImpulses();
}

void BulletObstacles::clearImpulses() {
  for (auto& obstacle : impl_->obstacles) {
    obstacle.linearImpulse = Vector3::Zero();
    obstacle.angularImpulse = Vector3::Zero();
  }
}

cloth::Vector3 BulletObstacles::gatheredImpulse(int obstacle) const {
  return impl_->checked(obstacle).linearImpulse;
}

btTransform BulletObstacles::transformAt(int obstacle, double time) const {
  return detail::toBullet(impl_->poseAt(impl_->checked(obstacle), time));
}

bool BulletObstacles::closestPoint(int obstacle, const cloth::Vector3& point, double time,
                                   cloth::ObstacleContact& contact) const {
  impl_->checked(obstacle);
  Impl::Placed placed;
  impl_->place(obstacle, time, placed);
  SurfacePoint surface;
  if (!Impl::nearest(placed, point, infinity, surface)) {
    return false;
  }
  const Index particle = contact.particle;
  contact = impl_->contact(placed, particle, surface);
  return true;
}

void BulletObstacles::findContacts(const cloth::ClothAsset& asset, const cloth::Vector& positions,
                                   double time, double detectionFactor,
                                   std::vector<cloth::ObstacleContact>& contacts,
                                   std::vector<cloth::ContactSpring>& edgeSprings) {
  Impl& m = *impl_;
  if (m.obstacles.empty()) {
    return;
  }
  detail::ParticleTree& tree = m.treeFor(&asset, positions);
  const btDbvtVolume cloth = tree.bounds();
  // An edge whose middle is near an obstacle may have both ends farther than the detection
  // distance: edges are looked for among particles within detection + the longest edge.
  double longestEdge = 0.0;  // m
  for (const auto& edge : tree.edges()) {
    longestEdge = std::max(
        longestEdge, (particlePosition(positions, edge[0]) - particlePosition(positions, edge[1]))
                         .squaredNorm());
  }
  longestEdge = std::sqrt(longestEdge);
  m.nearCloth(cloth, detectionFactor * m.largestThickness + longestEdge);
  const std::size_t firstSpring = edgeSprings.size();
  Impl::Placed& placed = m.placedA;
  for (const int index : m.nearObstacles) {
    m.place(index, time, placed);
    if (placed.partPoses.empty()) {
      continue;
    }
    const double detection = detectionFactor * placed.obstacle->properties.thickness;  // m
    const bool edgesToo = placed.obstacle->hasSegmentParts;
    const btDbvtVolume area = m.box(placed, detection + (edgesToo ? longestEdge : 0.0), cloth);
    if (!Intersect(area, cloth)) {
      continue;
    }
    m.nearParticles.clear();
    tree.query(area, m.nearParticles);
    m.nextStamp();
    for (const Index particle : m.nearParticles) {
      const SurfacePoint& surface = m.particleNearest(placed, positions, particle, detection);
      const auto i = static_cast<std::size_t>(particle);
      if (surface.distance < detection && surface.distance < m.bestDistance[i]) {
        m.bestDistance[i] = surface.distance;
        m.bestContact[i] = m.contact(placed, particle, surface);
      }
    }
    if (!edgesToo) {
      continue;
    }
    const auto& edges = tree.edges();
    for (const Index particle : m.nearParticles) {
      for (const Index* e = tree.edgesBegin(particle); e != tree.edgesEnd(particle); ++e) {
        const auto edge = static_cast<std::size_t>(*e);
        if (m.edgeStamp[edge] == m.stamp) {
          continue;
        }
        m.edgeStamp[edge] = m.stamp;
        m.edgeSpring(placed, positions, edges[edge][0], edges[edge][1], detection, edgeSprings);
      }
    }
    m.faceSprings(placed, tree, positions, longestEdge, detection, edgeSprings);
  }
  for (Index particle = 0; particle < tree.particleCount(); ++particle) {
    if (m.bestDistance[static_cast<std::size_t>(particle)] < infinity) {
      contacts.push_back(m.bestContact[static_cast<std::size_t>(particle)]);
    }
  }
  std::sort(edgeSprings.begin() + static_cast<std::ptrdiff_t>(firstSpring), edgeSprings.end(),
            // A total order, whatever order the tree's queries found them in: an edge's
            // spring and a triangle's on the same first two particles tied on those alone, and
            // a snapshot's resumed run summed them in another order. Two corners of one body in
            // one triangle differ in their weights.
            [](const cloth::ContactSpring& x, const cloth::ContactSpring& y) {
              return std::tie(x.particles, x.count, x.obstacle, x.weights) <
                     std::tie(y.particles, y.count, y.obstacle, y.weights);
            });
}

int BulletObstacles::checkStep(const cloth::ClothAsset& asset, const cloth::Vector& start,
                               const cloth::Vector& end, double time, double stepSize,
                               const std::vector<char>& inContact,
                               std::vector<cloth::ObstacleContact>& entering) {
  Impl& m = *impl_;
  if (m.obstacles.empty()) {
    return 0;
  }
  if (start.size() != end.size()) {
    throw std::invalid_argument("checkStep: start and end positions differ in size");
  }
  detail::ParticleTree& tree = m.treeFor(&asset, end);
  const btDbvtVolume cloth = tree.bounds();
  const auto& edges = tree.edges();
  double longestEdge = 0.0;  // m, at the end of the step
  for (const auto& edge : edges) {
    longestEdge =
        std::max(longestEdge,
                 (particlePosition(end, edge[0]) - particlePosition(end, edge[1])).squaredNorm());
  }
  longestEdge = std::sqrt(longestEdge);
  // m: the farthest a particle moved over the step; an edge that swept over a thin body starts
  // up to this far from where the body's box is looked for.
  double longestMove = 0.0;
  for (Index p = 0; p < tree.particleCount(); ++p)
    longestMove = std::max(longestMove,
                           (particlePosition(end, p) - particlePosition(start, p)).squaredNorm());
  longestMove = std::sqrt(longestMove);
  m.nearCloth(cloth, m.largestThickness + longestEdge + longestMove);
  const unsigned counted = m.nextStamp();
  int crossings = 0;  // edges and triangles
  Impl::Placed& atEnd = m.placedA;
  Impl::Placed& atStart = m.placedB;
  const auto flagged = [&inContact](Index particle) {
    return static_cast<std::size_t>(particle) < inContact.size() &&
           inContact[static_cast<std::size_t>(particle)] != 0;
  };
  for (const int index : m.nearObstacles) {
    m.place(index, time + stepSize, atEnd);
    if (atEnd.partPoses.empty()) {
      continue;
    }
    m.place(index, time, atStart);
    const double thickness = atEnd.obstacle->properties.thickness;
    // Every end of an edge that can pass through the obstacle lies within an edge length of
    // its box; the particles that end within the thickness are among them.
    // Edges over a thin feature (a rod, a wire, a plate's rim) that both particles went past
    // on either side: the edge met the feature during the step (swept_features.h). Features
    // thinner than the cloth's edges only: a thicker one stops the particles themselves.
    m.features.clear();
    for (std::size_t k = 0; k < atEnd.obstacle->parts.size(); ++k) {
      const detail::ShapePart& part = atEnd.obstacle->parts[k];
      const bool thin = part.kind == detail::ShapeKind::box
                            ? 2.0 * part.halfExtents.minCoeff() < longestEdge
                            : part.radius < longestEdge;
      if (thin)
        detail::featureSegments(part, atEnd.partPoses[k], m.features);
    }
    const double reach = std::max(thickness, longestEdge);  // m
    const double meshRange = 2.0 * reach;
    // The farthest a particle moved relative to the body over the step (m): its own motion and
    // the body's, turning about its origin.
    const auto& parts = atEnd.obstacle->parts;
    double radius = 0.0;
    for (const detail::ShapePart& part : parts)
      radius = std::max(radius, detail::reachRadius(part));
    const double relativeMove =
        longestMove + stepSize * (atEnd.obstacle->linearVelocity.norm() +
                                  atEnd.obstacle->angularVelocity.norm() * radius);
    m.nearParticles.clear();
    // An edge that swept over a feature, or a particle whose path went through or clipped the
    // body, may have started and ended a step's motion away; nearer than `reach` it is found
    // anyway.
    const bool sweeps = !m.features.empty() || relativeMove > reach;
    tree.query(m.box(atEnd, reach + (sweeps ? relativeMove : 0.0), cloth), m.nearParticles);
    m.nextStamp();
    // A particle's start position relative to the body, carried into the body's end pose.
    const auto carried = [&](Index particle) {
      return detail::carriedToEnd(atStart.pose, atEnd.pose, particlePosition(start, particle));
    };
    // Whether the particle's path relative to the body (from its carried start straight to its
    // end) went inside a part: a path shorter than the end distance cannot have.
    const auto pathThrough = [&](Index particle, double endDistance) {
      const Vector3 from = carried(particle);
      const Vector3 to = particlePosition(end, particle);
      if (!((to - from).norm() > endDistance))
        return false;
      for (std::size_t k = 0; k < parts.size(); ++k) {
        if (parts[k].kind != detail::ShapeKind::plane &&
            detail::segmentPenetrates(parts[k], atEnd.partPoses[k], from, to,
                                      penetrationTolerance, meshRange))
          return true;
      }
      return false;
    };
    for (const Index particle : m.nearParticles) {
      const SurfacePoint& last = m.particleNearest(atEnd, end, particle, reach);
      const auto i = static_cast<std::size_t>(particle);
      if (flagged(particle) || !(last.distance < m.bestDistance[i]))
        continue;
      const bool through = !(last.distance < thickness) && pathThrough(particle, last.distance);
      if (!(last.distance < thickness) && !through)
        continue;
      // The side the particle came from, unless it already started inside.
      SurfacePoint first;
      const bool outsideAtStart =
          Impl::nearest(atStart, particlePosition(start, particle), infinity, first) &&
          first.distance > 0.0;
      if (through && !outsideAtStart)
        continue;  // it left the body over the step: nothing to hold
      // A particle that went through wins over any margin it ended in.
      m.bestDistance[i] = through ? -infinity : last.distance;
      m.bestContact[i] = outsideAtStart ? m.contact(atStart, particle, first)
                                        : m.contact(atEnd, particle, last);
      m.bestContact[i].endDistance = last.distance;
      m.bestContact[i].endNormal = last.normal;
      m.bestContact[i].passedThrough = through;
    }

    // `lowest` bounds the edge's distance from the shape at the end, and so from its features
    // (inside it or on its surface): an edge that moved less than that relative to the body
    // cannot have met one.
    const auto sweptOver = [&](Index a, Index b, double lowest) {
      if (m.features.empty())
        return false;
      const Vector3 a0 = carried(a);
      const Vector3 b0 = carried(b);
      const Vector3 a1 = particlePosition(end, a), b1 = particlePosition(end, b);
      if (lowest > std::max((a1 - a0).norm(), (b1 - b0).norm()))
        return false;
      for (const auto& [p, q] : m.features) {
        if (detail::edgeMeetsSegment(a0, b0, a1, b1, p, q))
          return true;
      }
      return false;
    };

    // Edges through the inside. The signed distance changes at most as fast as the position,
    // so an edge of length L with end distances da, db stays above (da + db - L) / 2; for one
    // convex part the distance is convex along the edge and stays above the end tangents.
    const bool convex = parts.size() == 1 && detail::hasSegmentQuery(parts[0].kind);
    for (const Index particle : m.nearParticles) {
      for (const Index* e = tree.edgesBegin(particle); e != tree.edgesEnd(particle); ++e) {
        const auto edge = static_cast<std::size_t>(*e);
        if (m.edgeStamp[edge] == m.stamp || m.edgeCounted[edge] == counted) {
          continue;
        }
        m.edgeStamp[edge] = m.stamp;
        const Index first = edges[edge][0];
        const Index second = edges[edge][1];
        const Vector3 a = particlePosition(end, first);
        const Vector3 b = particlePosition(end, second);
        const SurfacePoint& endA = m.particleNearest(atEnd, end, first, reach);
        const SurfacePoint& endB = m.particleNearest(atEnd, end, second, reach);
        const double lowest = convex ? lowestAlong(endA, endB, b - a)
                                     : 0.5 * (std::min(endA.distance, reach) +
                                              std::min(endB.distance, reach) - (b - a).norm());
        // An edge through a part at the end that was through it at the start too (relative
        // to the body) did not cross during this step: a smaller step cannot clear it, and
        // counting it drove every later step to the floor (a sheet over a blade's rim, an edge
        // sunk 0.3 mm into it); its contact spring pushes it out.
        bool through = false;
        for (std::size_t k = 0; k < parts.size() && lowest < -penetrationTolerance; ++k) {
          through = detail::segmentPenetrates(parts[k], atEnd.partPoses[k], a, b,
                                              penetrationTolerance, meshRange) &&
                    !detail::segmentPenetrates(parts[k], atEnd.partPoses[k], carried(first),
                                               carried(second), penetrationTolerance, meshRange);
          if (through)
            break;
        }
        if (through || sweptOver(first, second, lowest)) {
          m.edgeCounted[edge] = counted;
          ++crossings;
        }
      }
    }

    // Triangles that passed over a face point (a box's corner) during the step, relative to the
    // body, or that end with a small ball's centre nearer than its radius.
    m.collectFacePoints(atEnd, longestEdge);
    for (const detail::FacePoint& point : m.facePoints) {
      m.trianglesNear(tree, point.point, point.radius + reach + relativeMove);
      for (const Index t : m.nearTriangles) {
        const auto& corners = tree.triangle(t);
        cloth::LinearMotion motion;
        motion.start[0] = motion.end[0] = point.point;
        for (int k = 0; k < 3; ++k) {
          const auto corner = static_cast<std::size_t>(k);
          motion.start[corner + 1] = carried(corners[corner]);
          motion.end[corner + 1] = particlePosition(end, corners[corner]);
        }
        detail::FaceContact face;
        const bool crossed =
            cloth::vertexTriangleCrossing(motion, penetrationTolerance) >= 0.0 ||
            (point.radius > 0.0 &&
             detail::faceContact(point, motion.end[1], motion.end[2], motion.end[3], 0.0, face) &&
             face.gap < -penetrationTolerance);
        if (crossed)
          ++crossings;
      }
    }
  }
  for (Index particle = 0; particle < tree.particleCount(); ++particle) {
    if (m.bestDistance[static_cast<std::size_t>(particle)] < infinity) {
      entering.push_back(m.bestContact[static_cast<std::size_t>(particle)]);
    }
  }
  return crossings;
}

int BulletObstacles::countPenetrations(const cloth::Vector& positions, double time) {
  Impl& m = *impl_;
  if (m.obstacles.empty() || positions.size() == 0) {
    return 0;
  }
  detail::ParticleTree& tree = m.treeFor(nullptr, positions);
  const btDbvtVolume cloth = tree.bounds();
  m.nearCloth(cloth, 0.0);
  int inside = 0;
  Impl::Placed& placed = m.placedA;
  for (const int index : m.nearObstacles) {
    m.place(index, time, placed);
    if (placed.partPoses.empty()) {
      continue;
    }
    m.nearParticles.clear();
    tree.query(m.box(placed, 0.0, cloth), m.nearParticles);
    for (const Index particle : m.nearParticles) {
      const auto i = static_cast<std::size_t>(particle);
      if (m.bestDistance[i] < infinity) {
        continue;  // already counted
      }
      SurfacePoint surface;
      if (Impl::nearest(placed, particlePosition(positions, particle), infinity, surface) &&
          surface.distance < -penetrationTolerance) {
        m.bestDistance[i] = surface.distance;
        ++inside;
      }
    }
  }
  return inside;
}

void BulletObstacles::addImpulse(int obstacle, const cloth::Vector3& point,
                                 const cloth::Vector3& impulse) {
  impl_->checked(obstacle);
  auto& target = impl_->obstacles[static_cast<std::size_t>(obstacle)];
  target.linearImpulse += impulse;
  target.angularImpulse += (point - target.framePose.translation).cross(impulse);
  target.stepLinearImpulse += impulse;
  target.stepAngularImpulse += (point - target.segmentPose.translation).cross(impulse);
}

void BulletObstacles::addResponse(int obstacle, const cloth::Vector3& point,
                                  const cloth::Vector3& other, const cloth::Matrix3& block) {
  impl_->checked(obstacle);
  auto& target = impl_->obstacles[static_cast<std::size_t>(obstacle)];
  if (!target.pushed())
    return;
  // A body moving at (u, w) moves a point x at u + w x (x - c) = [I, -[x - c]x] (u, w), so the
  // response on (u, w) is B(point)^T block B(other).
  const Vector3& centre = target.segmentPose.translation;
  const cloth::Matrix3 atPoint = crossMatrix(point - centre);
  const cloth::Matrix3 atOther = crossMatrix(other - centre);
  auto& response = target.stepResponse;
  response.block<3, 3>(0, 0) += block;
  response.block<3, 3>(0, 3) -= block * atOther;
  response.block<3, 3>(3, 0) += atPoint * block;
  response.block<3, 3>(3, 3) -= atPoint * block * atOther;
}

void BulletObstacles::moveBody(int obstacle, const cloth::Vector3& displacement,
                               double stepSize) {
  impl_->checked(obstacle);
  auto& target = impl_->obstacles[static_cast<std::size_t>(obstacle)];
  if (!movesBodies() || !target.pushed() || !(stepSize > 0.0) || !displacement.allFinite())
    return;
  // Where the cloth's next steps see it, and how fast it goes on (the particles it moved
  // took the same move over the step); Bullet gets the velocity as an impulse with the
  // cloth's others and the move itself at the frame's end (applyMoves).
  const Vector3 velocity = displacement / stepSize;
  target.segmentPose.translation += displacement;
  target.segmentVelocity += velocity;
  target.linearVelocity += velocity;
  target.linearImpulse += velocity / static_cast<double>(target.body->getInvMass());
  target.pendingMove += displacement;
}

void BulletObstacles::prepare(const cloth::ClothAsset& asset, const Vector& positions) {
  impl_->treeFor(&asset, positions);
}

bool BulletObstacles::movesBodies() const {
  return impl_->implicitCoupling;
}

void BulletObstacles::applyMoves() {
  for (auto& obstacle : impl_->obstacles) {
    if (obstacle.pendingMove.squaredNorm() == 0.0 || !obstacle.pushed())
      continue;
    btTransform transform = obstacle.body->getCenterOfMassTransform();
    transform.setOrigin(transform.getOrigin() + detail::toBullet(obstacle.pendingMove));
    obstacle.body->setCenterOfMassTransform(transform);
    obstacle.body->activate(true);
    obstacle.pendingMove = Vector3::Zero();
  }
}

void BulletObstacles::setImplicitCoupling(bool implicit) {
  impl_->implicitCoupling = implicit;
}

void BulletObstacles::endStep(double time) {
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  for (auto& obstacle : impl_->obstacles) {
    btRigidBody* body = obstacle.body;
    if (body == nullptr || !(body->getInvMass() > 0.0f)) {
      obstacle.stepResponse.setZero();
      continue;
    }
    const double elapsed = time - obstacle.segmentTime;
    // The body's velocities at the step's start, which the step held the cloth to (the
    // explicit scheme's predicted mean goes with a zero response), and the impulse of gravity
    // and the cloth over it (about the centre at the step's start).
    Vector6 impulse;
    const double inverseMass = body->getInvMass();
    impulse.head<3>() = (elapsed / inverseMass) * detail::fromBullet(body->getGravity());
    impulse.tail<3>().setZero();
    if (obstacle.properties.coupled) {
      impulse.head<3>() += obstacle.stepLinearImpulse;
      impulse.tail<3>() = obstacle.stepAngularImpulse;
    }
    // Backward Euler on the body with the cloth's impulse linearised about those velocities,
    // J(V) = J - R change (body_response.h): M change = J(V), so
    //   (I + M^-1 R) change = M^-1 J,   change = V - start.
    // Without a response (R = 0) this is the explicit update, change = M^-1 J. With it, a body
    // much lighter than the cloth's response moves as the cloth does instead of overshooting.
    Matrix6 inverseBodyMass = Matrix6::Zero();
    inverseBodyMass.block<3, 3>(0, 0) = inverseMass * cloth::Matrix3::Identity();
    if (obstacle.properties.coupled) {
      inverseBodyMass.block<3, 3>(3, 3) = detail::fromBullet(body->getInvInertiaTensorWorld());
    }
    const Matrix6 response = impl_->implicitCoupling ? obstacle.stepResponse : Matrix6::Zero();
    const Vector6 change = (Matrix6::Identity() + inverseBodyMass * response)
                               .partialPivLu()
                               .solve(inverseBodyMass * impulse);
    // What the linearised cloth gave beyond the step's impulses goes to Bullet with them, so
    // that the body leaves the frame at the velocity it had at the frame's last step.
    const Vector6 extra = -response * change;
    const Vector3& segmentCentre = obstacle.segmentPose.translation;
    obstacle.linearImpulse += extra.head<3>();
    obstacle.angularImpulse += extra.tail<3>() +
                               (segmentCentre - obstacle.framePose.translation).cross(extra.head<3>());
    // The body moves on from where it is now.
    obstacle.segmentPose = impl_->poseAt(obstacle, time);
    obstacle.segmentTime = time;
    obstacle.segmentVelocity += change.head<3>();
    // The next step holds the cloth to the body's velocity now. The explicit update instead
    // uses the predicted mean over the next step, the end velocity plus half this step's
    // change, which kept that staggered coupling from pumping energy into a box bouncing on
    // stiff cloth; with the implicit update the same predictor pumps it (the hammock's bodies
    // were thrown out more often with it, and a 0.05 kg box rose to 9 m).
    obstacle.linearVelocity = obstacle.segmentVelocity;
    if (!impl_->implicitCoupling)
      obstacle.linearVelocity += 0.5 * change.head<3>();
    obstacle.angularVelocity += change.tail<3>();
    obstacle.stepLinearImpulse = Vector3::Zero();
    obstacle.stepAngularImpulse = Vector3::Zero();
    obstacle.stepResponse.setZero();
  }
}

}  // namespace largesteps::bullet
