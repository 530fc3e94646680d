#include "largesteps/engine/physics_world.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace largesteps::engine {
namespace {

using cloth::Vector3;

btVector3 toBullet(const Vector3& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}

btTransform toBullet(const Pose& pose) {
  const Eigen::Quaterniond& q = pose.orientation;
  return btTransform(btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()),
                                  static_cast<btScalar>(q.z()), static_cast<btScalar>(q.w())),
                     toBullet(pose.position));
}

Vector3 fromBullet(const btVector3& v) {
  return Vector3(v.x(), v.y(), v.z());
}

Pose fromBullet(const btTransform& transform) {
  const btQuaternion q = transform.getRotation();
  // Eigen's constructor takes w first.
  return Pose{fromBullet(transform.getOrigin()),
              Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized()};
}

std::string text(const Vector3& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

std::string text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

bool positiveFinite(double value) {
  return std::isfinite(value) && value > 0.0;
}

// The rotation taking q0 to q1 as a rotation vector (axis times angle, rad), the shortest way.
Vector3 rotationVector(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1) {
  const Eigen::AngleAxisd turn((q1 * q0.conjugate()).normalized());
  return turn.axis() * turn.angle();
}

// `pose` moved for `seconds` at constant linear and angular (world frame) velocity.
Pose moved(const Pose& pose, const Vector3& linear, const Vector3& angular, double seconds) {
  Pose result;
  result.position = pose.position + seconds * linear;
  const double rate = angular.norm();  // rad/s
  result.orientation = pose.orientation;
  if (rate > 0.0) {
    result.orientation =
        (Eigen::Quaterniond(Eigen::AngleAxisd(rate * seconds, angular / rate)) * pose.orientation)
            .normalized();
  }
  return result;
}

// A checked pose with a unit orientation; `what` names it in the message.
Pose normalisedPose(const Pose& pose, const std::string& what) {
  const double norm = pose.orientation.norm();
  if (!pose.position.allFinite() || !pose.orientation.coeffs().allFinite() || !(norm > 0.0)) {
    throw std::invalid_argument(what +
                                " must be a finite position and a non-zero finite "
                                "orientation, got position " +
                                text(pose.position));
  }
  return Pose{pose.position, pose.orientation.normalized()};
}

class BodyChecker {
 public:
  BodyChecker(const std::string& name, int index)
      : label_(name.empty() ? "body #" + std::to_string(index) : "body \"" + name + "\"") {}

  [[noreturn]] void refuse(const std::string& field, const std::string& expected,
                           const std::string& got) const {
    throw std::invalid_argument(label_ + ": " + field + " must be " + expected + ", got " + got);
  }
  void positive(const std::string& field, double value, const char* unit) const {
    if (!positiveFinite(value))
      refuse(field, "positive and finite", text(value) + " " + unit);
  }
  const std::string& label() const { return label_; }

 private:
  std::string label_;
};

void checkShape(const BodyChecker& check, const ShapeDescription& shape) {
  switch (shape.kind) {
    case ShapeKind::Plane:
      if (!shape.normal.allFinite() || !(shape.normal.norm() > 0.0)) {
        check.refuse("shape.normal", "a finite non-zero vector", text(shape.normal));
      }
      if (!std::isfinite(shape.offset))
        check.refuse("shape.offset", "finite", text(shape.offset));
      break;
    case ShapeKind::Box:
      if (!shape.halfExtents.allFinite() || !(shape.halfExtents.minCoeff() > 0.0)) {
        check.refuse("shape.halfExtents", "positive and finite", text(shape.halfExtents) + " m");
      }
      break;
    case ShapeKind::Sphere:
      check.positive("shape.radius", shape.radius, "m");
      break;
    case ShapeKind::Capsule:
      check.positive("shape.radius", shape.radius, "m");
      if (!std::isfinite(shape.halfHeight) || shape.halfHeight < 0.0) {
        check.refuse("shape.halfHeight", "finite and not negative", text(shape.halfHeight) + " m");
      }
      break;
    case ShapeKind::TriangleMesh: {
      if (shape.vertices.empty())
        check.refuse("shape.vertices", "not empty", "none");
      if (shape.triangles.empty())
        check.refuse("shape.triangles", "not empty", "none");
      for (std::size_t i = 0; i < shape.vertices.size(); ++i) {
        if (!shape.vertices[i].allFinite()) {
          check.refuse("shape.vertices[" + std::to_string(i) + "]", "finite",
                       text(shape.vertices[i]));
        }
      }
      const auto count = static_cast<cloth::Index>(shape.vertices.size());
      for (std::size_t t = 0; t < shape.triangles.size(); ++t) {
        const auto& triangle = shape.triangles[t];
        const std::string field = "shape.triangles[" + std::to_string(t) + "]";
        for (const cloth::Index corner : triangle) {
          if (corner < 0 || corner >= count) {
            check.refuse(field, "indices in 0.." + std::to_string(count - 1),
                         std::to_string(corner));
          }
        }
        const Vector3& a = shape.vertices[triangle[0]];
        const Vector3 normal =
            (shape.vertices[triangle[1]] - a).cross(shape.vertices[triangle[2]] - a);
        if (!(normal.norm() > 0.0))
          check.refuse(field, "a triangle of non-zero area", "none");
      }
      break;
    }
  }
}

void checkDescription(const BodyChecker& check, const BodyDescription& body) {
  if (body.name.empty())
    check.refuse("name", "a non-empty string", "\"\"");
  checkShape(check, body.shape);
  if (!std::isfinite(body.friction) || body.friction < 0.0) {
    check.refuse("friction", "finite and not negative", text(body.friction));
  }
  check.positive("thickness", body.thickness, "m");
  switch (body.motion) {
    case Motion::Static:
      break;
    case Motion::Kinematic:
      if (!body.path)
        check.refuse("path", "set for a kinematic body", "an empty path");
      break;
    case Motion::Dynamic:
      if (!positiveFinite(body.mass)) {
        check.refuse("mass", "positive and finite for a dynamic body", text(body.mass) + " kg");
      }
      if (!body.shape.convex()) {
        check.refuse("shape.kind",
                     "a box, sphere or capsule for a dynamic body (Bullet cannot simulate dynamic "
                     "planes or concave meshes)",
                     body.shape.kind == ShapeKind::Plane ? "a plane" : "a triangle mesh");
      }
      if (!body.linearVelocity.allFinite()) {
        check.refuse("linearVelocity", "finite", text(body.linearVelocity));
      }
      if (!body.angularVelocity.allFinite()) {
        check.refuse("angularVelocity", "finite", text(body.angularVelocity));
      }
      break;
  }
}

}  // namespace

Path keyframedPath(std::vector<Keyframe> keys) {
  if (keys.empty())
    throw std::invalid_argument("keyframedPath: keys must not be empty");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string label = "keyframedPath: key " + std::to_string(i);
    if (!std::isfinite(keys[i].time)) {
      throw std::invalid_argument(label + ": time must be finite, got " + text(keys[i].time));
    }
    if (i > 0 && !(keys[i].time > keys[i - 1].time)) {
      throw std::invalid_argument(label + ": times must be strictly increasing, got " +
                                  text(keys[i].time) + " s after " + text(keys[i - 1].time) + " s");
    }
    keys[i].pose = normalisedPose(keys[i].pose, label + ": pose");
  }
  // Shared, so copying the path (std::function copies its target) does not copy the keys.
  auto shared = std::make_shared<const std::vector<Keyframe>>(std::move(keys));
  return [shared](double time) -> Pose {
    const std::vector<Keyframe>& k = *shared;
    if (!(time > k.front().time))
      return k.front().pose;  // before the first key (or NaN)
    if (time >= k.back().time)
      return k.back().pose;
    // The first key after `time`; it is neither the first nor past the end here.
    const auto next = std::upper_bound(k.begin(), k.end(), time,
                                       [](double t, const Keyframe& key) { return t < key.time; });
    const Keyframe& a = *(next - 1);
    const Keyframe& b = *next;
    const double s = (time - a.time) / (b.time - a.time);
    return Pose{a.pose.position + s * (b.pose.position - a.pose.position),
                a.pose.orientation.slerp(s, b.pose.orientation).normalized()};
  };
}

Path fixedPath(const Pose& pose) {
  const Pose checked = normalisedPose(pose, "fixedPath: pose");
  return [checked](double) { return checked; };
}

ShapeDescription ShapeDescription::plane(const Vector3& normal, double offset) {
  ShapeDescription shape;
  shape.kind = ShapeKind::Plane;
  shape.normal = normal;
  shape.offset = offset;
  return shape;
}

ShapeDescription ShapeDescription::box(const Vector3& halfExtents) {
  ShapeDescription shape;
  shape.kind = ShapeKind::Box;
  shape.halfExtents = halfExtents;
  return shape;
}

ShapeDescription ShapeDescription::sphere(double radius) {
  ShapeDescription shape;
  shape.kind = ShapeKind::Sphere;
  shape.radius = radius;
  return shape;
}

ShapeDescription ShapeDescription::capsule(double radius, double halfHeight) {
  ShapeDescription shape;
  shape.kind = ShapeKind::Capsule;
  shape.radius = radius;
  shape.halfHeight = halfHeight;
  return shape;
}

ShapeDescription ShapeDescription::triangleMesh(
    std::vector<Vector3> vertices, std::vector<std::array<cloth::Index, 3>> triangles) {
  ShapeDescription shape;
  shape.kind = ShapeKind::TriangleMesh;
  shape.vertices = std::move(vertices);
  shape.triangles = std::move(triangles);
  return shape;
}

bool ShapeDescription::convex() const {
  return kind == ShapeKind::Box || kind == ShapeKind::Sphere || kind == ShapeKind::Capsule;
}

BodyDescription BodyDescription::staticBody(std::string name, ShapeDescription shape,
                                            const Pose& pose) {
  BodyDescription body;
  body.name = std::move(name);
  body.shape = std::move(shape);
  body.motion = Motion::Static;
  body.pose = pose;
  return body;
}

BodyDescription BodyDescription::kinematicBody(std::string name, ShapeDescription shape,
                                               Path path) {
  BodyDescription body;
  body.name = std::move(name);
  body.shape = std::move(shape);
  body.motion = Motion::Kinematic;
  body.path = std::move(path);
  return body;
}

BodyDescription BodyDescription::dynamicBody(std::string name, ShapeDescription shape, double mass,
                                             const Pose& pose) {
  BodyDescription body;
  body.name = std::move(name);
  body.shape = std::move(shape);
  body.motion = Motion::Dynamic;
  body.mass = mass;
  body.pose = pose;
  return body;
}

BodyDescription BodyDescription::staticGround(std::string name, double height) {
  return staticBody(std::move(name), ShapeDescription::plane(Vector3::UnitY(), height));
}

BodyDescription BodyDescription::staticBox(std::string name, const Vector3& halfExtents,
                                           const Pose& pose) {
  return staticBody(std::move(name), ShapeDescription::box(halfExtents), pose);
}

BodyDescription BodyDescription::kinematicBox(std::string name, const Vector3& halfExtents,
                                              Path path) {
  return kinematicBody(std::move(name), ShapeDescription::box(halfExtents), std::move(path));
}

BodyDescription BodyDescription::dynamicBox(std::string name, const Vector3& halfExtents,
                                            double mass, const Pose& pose) {
  return dynamicBody(std::move(name), ShapeDescription::box(halfExtents), mass, pose);
}

PhysicsWorld::PhysicsWorld(const Vector3& gravity)
    : gravity_(gravity),
      configuration_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(configuration_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btSequentialImpulseConstraintSolver>()),
      world_(std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                       solver_.get(), configuration_.get())),
      obstacles_(std::make_unique<bullet::BulletObstacles>(*world_)) {
  // Bullet finds one contact point per step between a convex shape and a plane (or another
  // convex shape) unless asked for more: a box landing flat then touches on one corner first
  // and tips over. Perturbed queries give the whole face at the first touch.
  configuration_->setPlaneConvexMultipointIterations();
  configuration_->setConvexConvexMultipointIterations();
  // Bullet pushes penetrations shallower than 4 cm out through the velocity (Baumgarte), which
  // makes a box that sank 1 cm into the ground in one substep hop 2 cm back up. The split
  // impulse corrects positions without adding velocity; use it for every penetration.
  world_->getSolverInfo().m_splitImpulsePenetrationThreshold = 0;
  setGravity(gravity);
}

PhysicsWorld::~PhysicsWorld() {
  // The obstacles point at the bodies and the bodies are in the world: take them apart in
  // that order before the world itself goes.
  obstacles_.reset();
  for (Body& body : bodies_)
    world_->removeRigidBody(body.rigidBody.get());
  bodies_.clear();
}

void PhysicsWorld::setGravity(const Vector3& gravity) {
  if (!gravity.allFinite()) {
    throw std::invalid_argument("physics world: gravity must be finite, got " + text(gravity));
  }
  gravity_ = gravity;
  world_->setGravity(toBullet(gravity));
  for (Body& body : bodies_) {
    if (body.motion == Motion::Dynamic)
      body.rigidBody->setGravity(toBullet(gravity));
  }
}

void PhysicsWorld::setMaxSubStep(double seconds) {
  if (!positiveFinite(seconds)) {
    throw std::invalid_argument(
        "physics world: the longest substep must be positive and "
        "finite, got " +
        text(seconds) + " s");
  }
  maxSubStep_ = seconds;
}

int PhysicsWorld::addBody(const BodyDescription& description) {
  const int index = bodyCount();
  const BodyChecker check(description.name, index);
  if (inFrame_) {
    throw std::logic_error(check.label() + ": bodies are added between frames, not inside one");
  }
  checkDescription(check, description);
  if (byName_.count(description.name) != 0) {
    check.refuse(
        "name", "unique in the world",
        "a name body " + std::to_string(byName_.find(description.name)->second) + " already has");
  }

  Body body;
  body.name = description.name;
  body.description = description.shape;
  body.motion = description.motion;
  body.path = description.path;
  body.coupled = description.coupled;
  if (body.motion == Motion::Kinematic) {
    body.pose =
        normalisedPose(description.path(time_), check.label() + ": path(" + text(time_) + " s)");
  } else {
    body.pose = normalisedPose(description.pose, check.label() + ": pose");
  }

  const ShapeDescription& shape = description.shape;
  switch (shape.kind) {
    case ShapeKind::Plane:
      body.shape = std::make_unique<btStaticPlaneShape>(toBullet(shape.normal.normalized()),
                                                        static_cast<btScalar>(shape.offset));
      break;
    case ShapeKind::Box: {
      auto box = std::make_unique<btBoxShape>(toBullet(shape.halfExtents));
      box->setMargin(
          static_cast<btScalar>(std::min(kBoxMargin, 0.5 * shape.halfExtents.minCoeff())));
      body.shape = std::move(box);
      break;
    }
    case ShapeKind::Sphere:
      body.shape = std::make_unique<btSphereShape>(static_cast<btScalar>(shape.radius));
      break;
    case ShapeKind::Capsule:
      // Bullet's capsule takes the full cylinder length and lies along local y.
      body.shape = std::make_unique<btCapsuleShape>(static_cast<btScalar>(shape.radius),
                                                    static_cast<btScalar>(2.0 * shape.halfHeight));
      break;
    case ShapeKind::TriangleMesh: {
      body.mesh = std::make_unique<MeshStorage>();
      MeshStorage& mesh = *body.mesh;
      mesh.vertices.reserve(3 * shape.vertices.size());
      for (const Vector3& vertex : shape.vertices) {
        for (int axis = 0; axis < 3; ++axis) {
          mesh.vertices.push_back(static_cast<btScalar>(vertex[axis]));
        }
      }
      mesh.indices.reserve(3 * shape.triangles.size());
      for (const auto& triangle : shape.triangles) {
        mesh.indices.insert(mesh.indices.end(), triangle.begin(), triangle.end());
      }
      mesh.array = std::make_unique<btTriangleIndexVertexArray>(
          static_cast<int>(shape.triangles.size()), mesh.indices.data(),
          static_cast<int>(3 * sizeof(int)), static_cast<int>(shape.vertices.size()),
          mesh.vertices.data(), static_cast<int>(3 * sizeof(btScalar)));
      body.shape = std::make_unique<btBvhTriangleMeshShape>(mesh.array.get(), true);
      break;
    }
  }

  const bool dynamic = body.motion == Motion::Dynamic;
  const btScalar mass = dynamic ? static_cast<btScalar>(description.mass) : btScalar(0);
  btVector3 inertia(0, 0, 0);
  if (dynamic)
    body.shape->calculateLocalInertia(mass, inertia);
  // No motion state: the world transform is the only pose (nothing renders interpolated
  // poses between Bullet's substeps here).
  btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, body.shape.get(), inertia);
  info.m_startWorldTransform = toBullet(body.pose);
  info.m_friction = static_cast<btScalar>(description.friction);
  info.m_restitution = 0;
  body.rigidBody = std::make_unique<btRigidBody>(info);
  btRigidBody& rigid = *body.rigidBody;
  if (body.motion == Motion::Kinematic) {
    rigid.setCollisionFlags(rigid.getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    rigid.setActivationState(DISABLE_DEACTIVATION);
    rigid.setInterpolationWorldTransform(rigid.getWorldTransform());
  }
  if (dynamic) {
    rigid.setLinearVelocity(toBullet(description.linearVelocity));
    rigid.setAngularVelocity(toBullet(description.angularVelocity));
  }

  world_->addRigidBody(&rigid);
  if (dynamic)
    rigid.setGravity(toBullet(gravity_));
  try {
    body.obstacle = obstacles_->add(&rigid, {description.thickness, description.coupled});
  } catch (...) {
    world_->removeRigidBody(&rigid);
    throw;
  }
  recordFrameStart(body);
  bodies_.push_back(std::move(body));
  byName_.emplace(description.name, index);
  return index;
}

int PhysicsWorld::findBody(std::string_view name) const {
  const auto found = byName_.find(name);
  return found == byName_.end() ? -1 : found->second;
}

const PhysicsWorld::Body& PhysicsWorld::at(int index) const {
  if (index < 0 || index >= bodyCount()) {
    throw std::out_of_range("physics world: no body " + std::to_string(index) + " (there are " +
                            std::to_string(bodyCount()) + ")");
  }
  return bodies_[static_cast<std::size_t>(index)];
}

btRigidBody& PhysicsWorld::body(int index) {
  return *at(index).rigidBody;
}
const btRigidBody& PhysicsWorld::body(int index) const {
  return *at(index).rigidBody;
}
const std::string& PhysicsWorld::name(int index) const {
  return at(index).name;
}
Motion PhysicsWorld::motion(int index) const {
  return at(index).motion;
}
int PhysicsWorld::obstacleOf(int index) const {
  return at(index).obstacle;
}

Pose PhysicsWorld::pathPose(const Body& body, double time) const {
  const Pose pose = body.path(time);
  const double norm = pose.orientation.norm();
  if (!pose.position.allFinite() || !pose.orientation.coeffs().allFinite() || !(norm > 0.0)) {
    throw std::runtime_error("body \"" + body.name + "\": path at " + text(time) +
                             " s gave a non-finite position or a zero or non-finite orientation");
  }
  return Pose{pose.position, pose.orientation.normalized()};
}

void PhysicsWorld::recordFrameStart(Body& body) {
  const btRigidBody& rigid = *body.rigidBody;
  switch (body.motion) {
    case Motion::Static:
      body.frameStartPose = body.pose;
      body.frameStartLinearVelocity.setZero();
      body.frameStartAngularVelocity.setZero();
      break;
    case Motion::Kinematic:
      body.frameStartPose = body.pose;
      body.frameStartLinearVelocity = fromBullet(rigid.getLinearVelocity());
      body.frameStartAngularVelocity = fromBullet(rigid.getAngularVelocity());
      break;
    case Motion::Dynamic:
      body.frameStartPose = fromBullet(rigid.getWorldTransform());
      body.frameStartLinearVelocity = fromBullet(rigid.getLinearVelocity());
      body.frameStartAngularVelocity = fromBullet(rigid.getAngularVelocity());
      break;
  }
}

Pose PhysicsWorld::poseOf(int index) const {
  const Body& body = at(index);
  if (body.motion == Motion::Dynamic)
    return fromBullet(body.rigidBody->getWorldTransform());
  return body.pose;
}

Pose PhysicsWorld::poseAt(int index, double time) const {
  const Body& body = at(index);
  if (body.motion == Motion::Kinematic)
    return pathPose(body, time);
  return moved(body.frameStartPose, body.frameStartLinearVelocity, body.frameStartAngularVelocity,
               time - frameStart_);
}

namespace {
void checkFrame(const char* what, double time, double duration) {
  if (!std::isfinite(time) || !positiveFinite(duration)) {
    throw std::invalid_argument(std::string("physics world: ") + what +
                                " needs a finite time and a positive finite duration, got " +
                                text(time) + " s and " + text(duration) + " s");
  }
}
}  // namespace

void PhysicsWorld::beginFrame(double time, double duration) {
  checkFrame("beginFrame", time, duration);
  if (inFrame_)
    throw std::logic_error("physics world: beginFrame inside a frame");
  for (Body& body : bodies_) {
    if (body.motion != Motion::Kinematic)
      continue;
    const Pose start = pathPose(body, time);
    const Pose end = pathPose(body, time + duration);
    const Vector3 linear = (end.position - start.position) / duration;
    const Vector3 angular = rotationVector(start.orientation, end.orientation) / duration;
    btRigidBody& rigid = *body.rigidBody;
    const btTransform transform = toBullet(start);
    rigid.setWorldTransform(transform);
    // Bullet derives a kinematic body's velocity over each substep from this transform to the
    // one set before the substep (btRigidBody::saveKinematicState).
    rigid.setInterpolationWorldTransform(transform);
    rigid.setLinearVelocity(toBullet(linear));
    rigid.setAngularVelocity(toBullet(angular));
    rigid.setInterpolationLinearVelocity(toBullet(linear));
    rigid.setInterpolationAngularVelocity(toBullet(angular));
    body.pose = start;
    // The chord exactly, not its float copy in Bullet.
    body.frameStartPose = start;
    body.frameStartLinearVelocity = linear;
    body.frameStartAngularVelocity = angular;
  }
  // Broad-phase boxes at the frame-start poses, for the obstacles' queries: after a step Bullet
  // has moved the bodies but updates their boxes only at the next step.
  world_->updateAabbs();
  frameStart_ = time;
  for (Body& body : bodies_) {
    if (body.motion != Motion::Kinematic)
      recordFrameStart(body);
  }
  obstacles_->beginFrame(time);
  inFrame_ = true;
}

void PhysicsWorld::resumeAt(double time) {
  if (inFrame_)
    throw std::logic_error("physics world: resumeAt inside a frame");
  if (!std::isfinite(time))
    throw std::invalid_argument("physics world: resumeAt needs a finite time, got " + text(time));
  for (Body& body : bodies_) {
    if (body.motion != Motion::Kinematic)
      continue;
    body.pose = pathPose(body, time);
    body.rigidBody->setWorldTransform(toBullet(body.pose));
  }
  time_ = time;
}

void PhysicsWorld::endFrame(double time, double duration) {
  checkFrame("endFrame", time, duration);
  if (!inFrame_)
    throw std::logic_error("physics world: endFrame without beginFrame");
  // A sleeping body ignores impulses (Bullet integrates active bodies only): wake the ones the
  // cloth pushed.
  for (Body& body : bodies_) {
    if (body.motion != Motion::Dynamic || !body.coupled)
      continue;
    if (obstacles_->gatheredImpulse(body.obstacle).squaredNorm() > 0.0) {
      body.rigidBody->activate(true);
    }
  }
  // The pushed bodies go where the cloth's strain limiter carried them (moveBody).
  obstacles_->applyMoves();
  // Substeps of equal length h <= maxSubStep_ driven one at a time: Bullet's own fixed-step
  // mode (stepSimulation(T, max, fixed)) keeps the remainder of T that is not a whole number of
  // substeps for the next call, so the bodies would not be at time + T when the frame ends.
  // maxSubSteps = 0 makes each call exactly one step of h.
  const int substeps = std::max(1, static_cast<int>(std::ceil(duration / maxSubStep_ - 1e-9)));
  const double substep = duration / substeps;
  for (int k = 1; k <= substeps; ++k) {
    const double substepEnd = k == substeps ? time + duration : time + k * substep;
    // The cloth's impulses spread evenly over the frame, as the cloth gave them, so that the
    // body's path through the frame is the one the cloth saw (one impulse at the start would
    // lift a resting box by g T^2 / 2 every frame and make it lose its contacts).
    obstacles_->applyImpulses(1.0 / substeps);
    for (Body& body : bodies_) {
      if (body.motion != Motion::Kinematic)
        continue;
      body.pose = pathPose(body, substepEnd);
      body.rigidBody->setWorldTransform(toBullet(body.pose));
    }
    world_->stepSimulation(static_cast<btScalar>(substep), 0);
  }
  obstacles_->clearImpulses();
  time_ = time + duration;
  inFrame_ = false;
}

}  // namespace largesteps::engine
