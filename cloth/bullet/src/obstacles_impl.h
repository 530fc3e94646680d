#pragma once
// The state behind BulletObstacles (bullet_obstacles.h): the registered obstacles, the
// particle trees of the cloths it has seen, and the scratch the queries reuse. Private to
// largesteps_cloth_bullet.

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <limits>
#include <memory>
#include <unordered_map>
#include <vector>

#include "largesteps/cloth_bullet/bullet_obstacles.h"
#include "face_points.h"
#include "particle_tree.h"
#include "shape_distance.h"

namespace largesteps::bullet {

using cloth::Index;
using cloth::Vector;
using cloth::Vector3;
using detail::Pose;
using detail::SurfacePoint;

constexpr double infinity = std::numeric_limits<double>::infinity();
// Depth (m) below which a particle or edge counts as inside an obstacle: round-off of a
// particle held exactly on the surface must not count.
constexpr double penetrationTolerance = 1e-6;
// Edge springs only where the closest point is well inside the edge (its parameter s).
constexpr double springEdgeMargin = 0.05;
// ... and where the edge dips towards the obstacle by more than this fraction of the thickness
// below both of its ends. Over a smooth surface every chord between two resting particles is
// a little nearer than its ends (by L^2 / 8R: 0.07 mm for 1.6 cm edges on a 0.5 m sphere); the
// particle contacts already hold such an edge, and a spring on each would double their
// stiffness. A sharp feature between the particles dips the edge by about its own size.
constexpr double springMinimumDip = 0.1;
// Trees kept for different cloths (least recently used goes first).
constexpr std::size_t treeCacheSize = 8;

inline Vector3 particlePosition(const Vector& positions, Index particle) {
  return positions.segment<3>(3 * particle);
}

// A box widened by `amount` (m) plus float rounding of the coordinates (the tree and the
// broad phase hold float boxes).
btDbvtVolume widened(const btVector3& low, const btVector3& high, double amount);

// A lower bound of a convex signed distance f along the edge from A to B = A + along, from
// its values and slopes at the ends: f lies above both end tangents.
double lowestAlong(const SurfacePoint& a, const SurfacePoint& b, const Vector3& along);

struct BulletObstacles::Impl {
  struct Obstacle {
    btCollisionObject* object = nullptr;
    btRigidBody* body = nullptr;  // the object as a rigid body, or null
    ObstacleProperties properties;
    std::vector<detail::ShapePart> parts;
    bool hasSegmentParts = false;
    Pose framePose;                             // at frameTime; origin = centre of mass of a body
    // The body moves from segmentPose at segmentTime along these velocities: from the frame
    // start, until a dynamic body's velocities change at the end of a cloth step.
    Pose segmentPose;
    double segmentTime = 0.0;
    Vector3 linearVelocity = Vector3::Zero();   // m/s
    Vector3 angularVelocity = Vector3::Zero();  // rad/s, world frame
    // A coupled dynamic body's velocity at segmentTime; linearVelocity is the predicted mean
    // over the next step: this plus half the last step's change.
    Vector3 segmentVelocity = Vector3::Zero();
    Vector3 stepLinearImpulse = Vector3::Zero();   // N s, since the last endStep
    Vector3 stepAngularImpulse = Vector3::Zero();  // N m s, about the segment's centre
    // The cloth's response to the body over the step (collider.h, addResponse), on the body's
    // velocities (linear, then angular about the segment's centre): N s per m/s, N m s per rad/s.
    Eigen::Matrix<double, 6, 6> stepResponse = Eigen::Matrix<double, 6, 6>::Zero();
    bool moving = false;
    Vector3 pendingMove = Vector3::Zero();     // m, moveBody's since the frame began
    Vector3 linearImpulse = Vector3::Zero();   // N s
    Vector3 angularImpulse = Vector3::Zero();  // N m s, about the frame-start centre

    // A coupled dynamic body: the cloth's contacts and springs push it back.
    bool pushed() const { return properties.coupled && body != nullptr && body->getInvMass() > 0.0f; }
  };

  // An obstacle where it is at one query time.
  struct Placed {
    const Obstacle* obstacle = nullptr;
    int index = -1;
    Pose pose;
    std::vector<Pose> partPoses;

    Vector3 surfaceVelocity(const Vector3& point) const {
      return obstacle->linearVelocity + obstacle->angularVelocity.cross(point - pose.translation);
    }
  };

  explicit Impl(btCollisionWorld& collisionWorld) : world(collisionWorld) {}

  btCollisionWorld& world;
  std::vector<Obstacle> obstacles;
  std::unordered_map<const btCollisionObject*, int> indexOf;
  double frameTime = 0.0;
  double largestThickness = 0.0;
  bool implicitCoupling = true;  // setImplicitCoupling

  std::vector<std::unique_ptr<detail::ParticleTree>> trees;
  unsigned long long useCounter = 0;

  // Scratch kept between calls so that queries do not allocate once warm.
  std::vector<int> nearObstacles;
  std::vector<Index> nearParticles;
  std::vector<std::pair<Vector3, Vector3>> features;  // checkStep: the thin features of a body
  std::vector<double> bestDistance;  // per particle
  std::vector<cloth::ObstacleContact> bestContact;
  std::vector<unsigned> particleStamp;  // the stamp under which particleSurface is valid
  std::vector<SurfacePoint> particleSurface;
  std::vector<unsigned> edgeStamp;
  std::vector<unsigned> edgeCounted;
  std::vector<detail::FacePoint> facePoints;  // of the obstacle at hand
  std::vector<Index> faceParticles;
  std::vector<Index> nearTriangles;
  unsigned stamp = 0;
  Placed placedA;
  Placed placedB;

  void record(Obstacle& obstacle) const;

  const Obstacle& checked(int obstacle) const;

  // The segment's pose moved along the current velocities for time - segmentTime.
  Pose poseAt(const Obstacle& obstacle, double time) const;

  void place(int index, double time, Placed& placed) const;

  // Nearest surface over the obstacle's parts (the first part wins ties).
  static bool nearest(const Placed& placed, const Vector3& point, double range,
                      SurfacePoint& result);

  // The obstacle's box at its placed pose, widened by `reach` (m). For a plane facing along
  // an axis only the slab within reach of it (and everything behind it) is kept.
  btDbvtVolume box(const Placed& placed, double reach, const btDbvtVolume& cloth) const;

  // Obstacles that may lie within `reach` (m) of the cloth box: the world's broad phase for
  // resting ones, plus every moving one (its broad-phase box is where the world last saw it,
  // not where it is at the query time) and any not in the broad phase. Ascending indices.
  void nearCloth(const btDbvtVolume& cloth, double reach);

  detail::ParticleTree& treeFor(const cloth::ClothAsset* asset, const Vector& positions);

  unsigned nextStamp();

  cloth::ObstacleContact contact(const Placed& placed, Index particle,
                                 const SurfacePoint& surface) const;

  // The obstacle-level surface of a particle under the current stamp, computed when missing.
  const SurfacePoint& particleNearest(const Placed& placed, const Vector& positions, Index particle,
                                      double range);

  void edgeSpring(const Placed& placed, const Vector& positions, Index a, Index b, double range,
                  std::vector<cloth::ContactSpring>& springs);

  // The placed obstacle's face points (face_points.h) for a cloth whose longest edge is this.
  void collectFacePoints(const Placed& placed, double longestEdge);

  // The triangles with a corner among the particles within `reach` (m) of the point, each once,
  // ascending.
  void trianglesNear(detail::ParticleTree& tree, const Vector3& point, double reach);
  // Springs holding the triangles a round face point (a small sphere, a rod's end) or a pushed
  // box's corner lies under within its thickness, where the triangle's particles are
  // farther (they do not hold it themselves).
  void faceSprings(const Placed& placed, detail::ParticleTree& tree, const Vector& positions,
                   double longestEdge, double range, std::vector<cloth::ContactSpring>& springs);
};

}  // namespace largesteps::bullet
