#pragma once
// Obstacles from a Bullet collision world: the ObstacleCollider of the solver (collider.h) over
// any btCollisionWorld, ours (engine/physics_world.h) or a game's own. Only objects registered
// with add() are obstacles; the rest of the world is ignored.
//
// Queries: the cloth's particles are leaves of a btDbvt (Bullet's dynamic AABB tree, the one
// its broad phase uses), built once per cloth asset and refitted (never rebuilt) each query;
// the world's broad phase gives the obstacles whose boxes overlap the cloth's, and the tree
// gives the particles inside each obstacle's box, so no query loops over particles x bodies.
// Obstacles with a velocity, or not in the broad phase, are always candidates (the broad
// phase holds where the world last saw a body, not where it is at the query time); a body
// teleported without the world updating its box is seen once the world updates it.
//
// Surfaces (all in double precision; the Bullet here is float): the shape as the user
// described it. btStaticPlaneShape; btBoxShape with getHalfExtentsWithMargin() (the extents
// given to the constructor; Bullet shrinks its core box by the margin, the corners are sharp
// here); btSphereShape, btCapsuleShape (any up axis) and btCylinderShape (X, Y, Z; sharp rims)
// exactly; other btConvexShapes by Bullet's GJK (EPA inside) with the shape's own margin, the
// surface Bullet collides with (float accuracy, about 1e-5 m; inside a curved hull or cone
// EPA's normal can be a few degrees off); btBvhTriangleMeshShape (and the scaled and
// multi-material kinds) by the nearest triangle from the mesh's own BVH, assuming a closed
// mesh wound counter-clockwise seen from outside: a point behind its nearest triangle is
// inside; btCompoundShape by its children (the nearest child). Other shapes (heightfields,
// soft bodies) are ignored. A mesh is searched only as far as a query needs (findContacts:
// the detection distance), so a particle deeper inside a closed mesh than that is not
// reported by findContacts; closestPoint and countPenetrations search without limit.
//
// Edge springs (findContacts): for the convex kinds, not planes or meshes. The particles
// looked at are those within detection distance + the longest cloth edge of the obstacle's
// box, so an edge whose middle is near a feature is found even when both ends are farther.
// A spring needs the edge's closest point inside the edge (0.05 < s < 0.95), nearer than the
// thickness, and both ends farther than it by a tenth of the thickness: over a smooth surface
// every chord between resting particles is a hair nearer than its ends, and those edges are
// already held by their particles' contacts.
//
// Everything is serial and in a fixed order: results never depend on threads. One
// BulletObstacles is not safe to query from two threads at once (it keeps scratch buffers).

#include <btBulletCollisionCommon.h>

#include <memory>
#include <vector>

#include "largesteps/cloth/collider.h"

namespace largesteps::bullet {

struct ObstacleProperties {
  double thickness = 0.01;  // collision margin, m: cloth is held this far from the surface
  // Whether the cloth's impulses move the body (dynamic bodies only; static and kinematic ones
  // are never moved). Off for a body that should not be pushed by cloth.
  bool coupled = true;
};

class BulletObstacles final : public cloth::ObstacleCollider {
 public:
  explicit BulletObstacles(btCollisionWorld& world);
  ~BulletObstacles() override;

  // Makes `object` an obstacle; returns its index (the `obstacle` of contacts and springs).
  // Its friction coefficient is the object's own (btCollisionObject::getFriction()), read at
  // each query. The pose and velocities are recorded now as at the current frame start.
  // Throws std::invalid_argument for a null object, one already added, or a thickness that
  // is not positive and finite. The object must outlive this.
  int add(btCollisionObject* object, const ObstacleProperties& properties);
  int obstacleCount() const;
  btCollisionObject* object(int obstacle) const;

  // Records every obstacle's pose and (for rigid bodies, btRigidBody::upcast) linear and
  // angular velocity at the frame start `time` (s); plain collision objects do not move.
  // Within the frame, queries at time t see each body moved from that pose along those
  // velocities for t - time seconds (rotation about its centre of mass, the origin of a rigid
  // body's transform), and surface velocities are v + w x (point - centre). Also re-reads the
  // shapes, so a shape rescaled between frames is seen.
  void beginFrame(double time);
  // Applies `share` (0..1] of the gathered impulses to the coupled dynamic rigid bodies
  // (inverse mass > 0) with applyCentralImpulse and applyTorqueImpulse (the angular impulse
  // about the centre of mass at the frame start) and wakes them. A world stepping the frame in
  // n substeps applies 1/n before each, then clears; share 1 applies and clears at once.
  void applyImpulses(double share = 1.0);
  // Forgets the gathered impulses.
  void clearImpulses();
  // The impulses gathered since the last applyImpulses (N s), summed per obstacle, for tests.
  cloth::Vector3 gatheredImpulse(int obstacle) const;

  // The body's transform at `time` within the frame.
  btTransform transformAt(int obstacle, double time) const;
  // Closest point of one obstacle's surface to `point` at `time`: fills normal, point,
  // surfaceVelocity, distance (signed), thickness, friction and obstacle of `contact`
  // (particle is left as is). Exact for meshes (no search limit). False when the shape is
  // of a kind not supported. Throws std::out_of_range for an unknown obstacle.
  bool closestPoint(int obstacle, const cloth::Vector3& point, double time,
                    cloth::ObstacleContact& contact) const;

  // cloth::ObstacleCollider. findContacts: one contact per particle (the deepest obstacle,
  // the lower index on a tie), ordered by particle; springs ordered by edge, then obstacle.
  // checkStep: as collider.h, with `entering` ordered by particle (the deepest at the end
  // when several obstacles are near); surfaceVelocity is taken where the normal is. The
  // returned edge count counts an edge once, when some point of it is more than 1e-6 m inside
  // an obstacle at the end. countPenetrations: particles more than 1e-6 m inside the shapes
  // themselves (not the thickness). Positions are 3n entries for the asset's n particles
  // (std::invalid_argument otherwise).
  void findContacts(const cloth::ClothAsset& asset, const cloth::Vector& positions, double time,
                    double detectionFactor, std::vector<cloth::ObstacleContact>& contacts,
                    std::vector<cloth::ContactSpring>& edgeSprings) override;
  int checkStep(const cloth::ClothAsset& asset, const cloth::Vector& start,
                const cloth::Vector& end, double time, double stepSize,
                const std::vector<char>& inContact,
                std::vector<cloth::ObstacleContact>& entering) override;
  int countPenetrations(const cloth::Vector& positions, double time) override;
  void addImpulse(int obstacle, const cloth::Vector3& point,
                  const cloth::Vector3& impulse) override;
  void addResponse(int obstacle, const cloth::Vector3& point, const cloth::Vector3& other,
                   const cloth::Matrix3& block) override;
  // Two-way coupling within the frame: a coupled dynamic body's velocities take the impulses of
  // the step and gravity over it, implicitly with the cloth's response (body_response.h), and
  // the body moves on from where it is along them. Coupling at the cloth's step rate rather
  // than once a frame keeps a heavy box on stiff cloth from bouncing, and the implicit update
  // keeps a light one from being thrown out; Bullet still steps the body over the whole frame,
  // with the sum of the impulses and what the implicit update added to them.
  void endStep(double time) override;
  void moveBody(int obstacle, const cloth::Vector3& displacement, double stepSize) override;
  // With the implicit coupling only: the explicit scheme stays as it was, for comparisons.
  bool movesBodies() const override;
  // Builds the cloth's particle tree (the broad phase's) now.
  void prepare(const cloth::ClothAsset& asset, const cloth::Vector& positions) override;
  // Moves the pushed bodies by what the cloth's strain limiter moved them in the frame
  // (moveBody); the owner calls it at the frame's end, before stepping the bodies.
  void applyMoves();
  // false: the bodies take the step's impulses explicitly (change = M^-1 J) and the cloth's
  // next step sees them at a predicted mean velocity, the scheme before the implicit update;
  // for comparisons (largesteps bench's coupling rows, the tests' controls). true by default.
  void setImplicitCoupling(bool implicit);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace largesteps::bullet
