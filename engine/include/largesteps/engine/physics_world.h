#pragma once
// The engine's rigid bodies: a Bullet dynamics world with static, kinematic (animated along a
// path) and dynamic bodies, and the cloth's view of them as obstacles (bullet_obstacles.h).
//
// Frame protocol. A cloth advancing from time t to t + T sees every body move along a straight
// chord: the body's pose at t, moved by its velocities at t (for a kinematic body the chord
// velocities, which end exactly on path(t + T)). Once, cloth.setObstacles(&world.obstacles());
// then every frame:
//
//   world.beginFrame(t, T);           // kinematic bodies at path(t) with chord velocities
//   attachments.update(cloth, world, t, T);
//   cloth.advance(T);                 // queries world.obstacles(), gathers impulses
//   world.endFrame(t, T);             // impulses applied, rigid bodies stepped to t + T
//
// Bullet here is Debian's single-precision build (btScalar is float), so what goes through
// Bullet's transforms is exact to about 1e-7 relative. The world keeps the exact double pose of
// static and kinematic bodies and hands out those (poseOf, poseAt).
//
// +y is up; lengths are m, masses kg, times s, angles rad.

#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "largesteps/cloth/types.h"
#include "largesteps/cloth_bullet/bullet_obstacles.h"

namespace largesteps::engine {

// A rigid placement: x_world = orientation * x_local + position. Write Pose::at(p) or
// Pose{p, q}, not Pose{p, {}}: `{}` leaves an Eigen quaternion uninitialised.
struct Pose {
  cloth::Vector3 position = cloth::Vector3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit

  static Pose at(const cloth::Vector3& position,
                 const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity()) {
    return Pose{position, orientation};
  }

  cloth::Vector3 toWorld(const cloth::Vector3& local) const {
    return orientation * local + position;
  }
  cloth::Vector3 toLocal(const cloth::Vector3& world) const {
    return orientation.conjugate() * (world - position);
  }
};

// Where a kinematic body is at an absolute simulated time.
using Path = std::function<Pose(double time)>;

struct Keyframe {
  double time = 0.0;  // s
  Pose pose;
};

// A path through keyframes: linear in position, slerp (shortest arc) in orientation, holding the
// first pose before the first key and the last pose after the last. Orientations are
// normalised. Throws std::invalid_argument when `keys` is empty, its times are not strictly
// increasing, or a value is not finite (or an orientation is zero).
Path keyframedPath(std::vector<Keyframe> keys);
// A path that stays at one pose.
Path fixedPath(const Pose& pose);

enum class ShapeKind { Plane, Box, Sphere, Capsule, TriangleMesh };

// A body's shape in its own frame. Only the fields of `kind` are read.
struct ShapeDescription {
  ShapeKind kind = ShapeKind::Box;
  // Plane: the points x with normal . x = offset; the body is the half space below it. The
  // normal need not be unit (it is normalised) but must not be zero.
  cloth::Vector3 normal = cloth::Vector3::UnitY();
  double offset = 0.0;                                         // m
  cloth::Vector3 halfExtents = cloth::Vector3::Constant(0.5);  // Box, m
  double radius = 0.5;                                         // Sphere and Capsule, m
  double halfHeight = 0.5;  // Capsule: half the length of the cylinder part along local y, m
  // TriangleMesh: vertices (m) and triangles as index triples (counter-clockwise seen from
  // outside). Concave meshes are fine for static and kinematic bodies only.
  std::vector<cloth::Vector3> vertices;
  std::vector<std::array<cloth::Index, 3>> triangles;

  static ShapeDescription plane(const cloth::Vector3& normal, double offset = 0.0);
  static ShapeDescription box(const cloth::Vector3& halfExtents);
  static ShapeDescription sphere(double radius);
  static ShapeDescription capsule(double radius, double halfHeight);
  static ShapeDescription triangleMesh(std::vector<cloth::Vector3> vertices,
                                       std::vector<std::array<cloth::Index, 3>> triangles);

  // Whether Bullet can simulate the shape as a dynamic body (box, sphere, capsule).
  bool convex() const;
};

enum class Motion {
  Static,     // never moves
  Kinematic,  // follows its path; pushes dynamic bodies and cloth, is never pushed
  Dynamic,    // simulated by Bullet under gravity, contacts and the cloth's impulses
};

struct BodyDescription {
  std::string name;  // unique in the world, not empty
  ShapeDescription shape;
  Motion motion = Motion::Static;
  Pose pose;                // static and dynamic: the initial pose; unused by kinematic bodies
  Path path;                // kinematic: the pose at each time (required)
  double mass = 0.0;        // kg, dynamic only (required > 0)
  double friction = 0.5;    // Coulomb coefficient against cloth and (as a product) rigid bodies
  double thickness = 0.01;  // m, the cloth is held this far out of the surface
  bool coupled = true;      // dynamic: the cloth's impulses move the body
  cloth::Vector3 linearVelocity = cloth::Vector3::Zero();   // dynamic, initial, m/s
  cloth::Vector3 angularVelocity = cloth::Vector3::Zero();  // dynamic, initial, rad/s (world)

  static BodyDescription staticBody(std::string name, ShapeDescription shape,
                                    const Pose& pose = {});
  static BodyDescription kinematicBody(std::string name, ShapeDescription shape, Path path);
  static BodyDescription dynamicBody(std::string name, ShapeDescription shape, double mass,
                                     const Pose& pose = {});
  // The ground: the half space y <= height.
  static BodyDescription staticGround(std::string name, double height = 0.0);
  static BodyDescription staticBox(std::string name, const cloth::Vector3& halfExtents,
                                   const Pose& pose = {});
  static BodyDescription kinematicBox(std::string name, const cloth::Vector3& halfExtents,
                                      Path path);
  static BodyDescription dynamicBox(std::string name, const cloth::Vector3& halfExtents,
                                    double mass, const Pose& pose = {});
};

// Bullet settings chosen here (see the constructor): convex-plane and convex-convex contacts
// are generated with perturbation so a box landing flat gets its whole face at the first touch
// (Bullet's default, one point a step, tips it over), and every penetration is corrected by the
// split impulse (Bullet's default adds velocity for those shallower than 4 cm: a hop). Collision
// between rigid bodies is discrete, without CCD: at the first touch a body may sink up to one
// substep's travel before it is pushed out. Between two rigid bodies Bullet uses the product of
// their friction coefficients (two bodies at 0.5 slide at 0.25); against cloth a body's own.
// Inside Bullet a kinematic body is moved to path(t) at every substep end, so rigid bodies meet
// the real path; the cloth sees the chord.
class PhysicsWorld {
 public:
  // Bullet's substeps are at most this long (s): 4 per frame at 60 fps, 8 at 30. Bullet's
  // contact solver is tuned for about 1/60 s; shorter steps keep small boxes (10 cm) resting
  // without visible sinking or jitter, at a small cost.
  static constexpr double kDefaultMaxSubStep = 1.0 / 240.0;
  // Collision margin of box shapes, m. Bullet's default (0.04) rounds every edge and corner by
  // 4 cm; Bullet keeps a box's outer size and shrinks its core by the margin, so faces are
  // exact and edges are rounded by this much (at most half the smallest half extent). Spheres
  // and capsules have no separate margin (their radius is their margin) and planes and triangle
  // meshes keep Bullet's concave default of 0, so those surfaces are exact.
  static constexpr double kBoxMargin = 0.001;

  explicit PhysicsWorld(const cloth::Vector3& gravity = cloth::Vector3(0.0, -9.81, 0.0));
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // m/s^2. Applied to every dynamic body, sleeping ones too (Bullet's own setGravity skips
  // those).
  void setGravity(const cloth::Vector3& gravity);
  cloth::Vector3 gravity() const { return gravity_; }
  // Longest Bullet substep, s (positive).
  void setMaxSubStep(double seconds);
  double maxSubStep() const { return maxSubStep_; }

  // Validates the description and adds the body; returns its index (0, 1, ... in order).
  // Throws std::invalid_argument naming the body, the field and what was expected. A kinematic
  // body starts at path(time()). Bodies are added between frames (std::logic_error inside one).
  int addBody(const BodyDescription& description);
  // The index of the body of that name, or -1.
  int findBody(std::string_view name) const;
  int bodyCount() const { return static_cast<int>(bodies_.size()); }
  // All of these throw std::out_of_range for an index that is not a body.
  btRigidBody& body(int index);
  const btRigidBody& body(int index) const;
  const std::string& name(int index) const;
  Motion motion(int index) const;
  int obstacleOf(int index) const;  // the body's index in obstacles()
  const ShapeDescription& shapeOf(int index) const { return at(index).description; }

  // The body's pose now: exact for static and kinematic bodies, Bullet's (float) transform for
  // dynamic ones.
  Pose poseOf(int index) const;
  // The pose at `time` as the current frame's cloth sees it: kinematic bodies are on their path;
  // the others move from their frame-start pose along their frame-start velocities (as
  // BulletObstacles::transformAt moves them). Before the first frame, the frame starts at 0.
  Pose poseAt(int index, double time) const;

  void beginFrame(double time, double duration);
  void endFrame(double time, double duration);
  // End of the last frame stepped (0 before the first), s.
  double time() const { return time_; }
  // Continues a run from a snapshot (scene_snapshot.h): the world as endFrame leaves it at
  // `time`, kinematic bodies on their paths there. Static bodies never move, and the dynamic
  // bodies' Bullet state is the snapshot's to set (body()). Throws std::logic_error inside a
  // frame, std::invalid_argument for a time that is not finite.
  void resumeAt(double time);
  bool inFrame() const { return inFrame_; }

  bullet::BulletObstacles& obstacles() { return *obstacles_; }
  const bullet::BulletObstacles& obstacles() const { return *obstacles_; }
  btDiscreteDynamicsWorld& dynamicsWorld() { return *world_; }

 private:
  // Triangles handed to Bullet by pointer: the world keeps them alive.
  struct MeshStorage {
    std::vector<int> indices;
    std::vector<btScalar> vertices;  // x, y, z per vertex
    std::unique_ptr<btTriangleIndexVertexArray> array;
  };
  struct Body {
    std::string name;
    ShapeDescription description;  // as given to addBody
    Motion motion = Motion::Static;
    Path path;
    bool coupled = true;
    int obstacle = -1;
    std::unique_ptr<MeshStorage> mesh;
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> rigidBody;  // declared last: destroyed before its shape
    Pose pose;  // static: its pose; kinematic: where it was last put (exact)
    Pose frameStartPose;
    cloth::Vector3 frameStartLinearVelocity = cloth::Vector3::Zero();
    cloth::Vector3 frameStartAngularVelocity = cloth::Vector3::Zero();
  };

  const Body& at(int index) const;
  Pose pathPose(const Body& body, double time) const;
  void recordFrameStart(Body& body);

  cloth::Vector3 gravity_;
  double maxSubStep_ = kDefaultMaxSubStep;
  double time_ = 0.0;
  double frameStart_ = 0.0;
  bool inFrame_ = false;

  std::unique_ptr<btDefaultCollisionConfiguration> configuration_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::unique_ptr<bullet::BulletObstacles> obstacles_;
  std::vector<Body> bodies_;
  std::map<std::string, int, std::less<>> byName_;
};

}  // namespace largesteps::engine
