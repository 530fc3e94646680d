// BulletObstacles: closest points of every supported shape against hand-computed values, moving
// bodies, the contact and edge-spring queries against brute force, the step check, penetration
// counts and the impulses handed back to Bullet.

#include <catch2/catch.hpp>

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/triangle_mesh.h"
#include "largesteps/cloth_bullet/bullet_obstacles.h"

namespace {

using largesteps::bullet::BulletObstacles;
using largesteps::bullet::ObstacleProperties;
using largesteps::cloth::ClothAsset;
using largesteps::cloth::ContactSpring;
using largesteps::cloth::Index;
using largesteps::cloth::ObstacleContact;
using largesteps::cloth::TriangleMesh;
using largesteps::cloth::Vector;
using largesteps::cloth::Vector2;
using largesteps::cloth::Vector3;

btVector3 toBullet(const Vector3& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}
Vector3 fromBullet(const btVector3& v) {
  return Vector3(static_cast<double>(v.x()), static_cast<double>(v.y()),
                 static_cast<double>(v.z()));
}

btTransform pose(const Vector3& axis, double angle, const Vector3& origin) {
  return btTransform(btQuaternion(toBullet(axis.normalized()), static_cast<btScalar>(angle)),
                     toBullet(origin));
}

// The two placements every closest-point test runs in: the identity, and rotated + moved.
std::vector<btTransform> placements() {
  return {btTransform::getIdentity(), pose(Vector3(1.0, 2.0, -0.5), 0.7, Vector3(0.3, -1.2, 2.5))};
}

Vector3 apply(const btTransform& transform, const Vector3& local) {
  return fromBullet(transform * toBullet(local));
}
Vector3 rotate(const btTransform& transform, const Vector3& local) {
  return fromBullet(transform.getBasis() * toBullet(local));
}

// A dynamics world owning its shapes and bodies.
class TestWorld {
 public:
  TestWorld()
      : dispatcher(&configuration), world(&dispatcher, &broadphase, &solver, &configuration) {}
  ~TestWorld() {
    for (auto& body : bodies) {
      world.removeRigidBody(body.get());
    }
  }
  TestWorld(const TestWorld&) = delete;
  TestWorld& operator=(const TestWorld&) = delete;

  btRigidBody* add(std::unique_ptr<btCollisionShape> shape, const btTransform& placement,
                   double mass = 0.0) {
    btVector3 inertia(0.0f, 0.0f, 0.0f);
    if (mass > 0.0) {
      shape->calculateLocalInertia(static_cast<btScalar>(mass), inertia);
    }
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), nullptr, shape.get(),
                                                  inertia);
    info.m_startWorldTransform = placement;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    shapes.push_back(std::move(shape));
    world.addRigidBody(bodies.back().get());
    return bodies.back().get();
  }

  // A kinematic body moving at `linear` (m/s) and `angular` (rad/s).
  btRigidBody* addMoving(std::unique_ptr<btCollisionShape> shape, const btTransform& placement,
                         const Vector3& linear, const Vector3& angular) {
    btRigidBody* body = add(std::move(shape), placement);
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    body->setActivationState(DISABLE_DEACTIVATION);
    body->setLinearVelocity(toBullet(linear));
    body->setAngularVelocity(toBullet(angular));
    return body;
  }

  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher;
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
};

// A closed box of triangles, wound counter-clockwise seen from outside.
std::unique_ptr<btCollisionShape> boxMesh(TestWorld& world, const Vector3& half) {
  auto mesh = std::make_unique<btTriangleMesh>();
  for (int axis = 0; axis < 3; ++axis) {
    for (const double side : {-1.0, 1.0}) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      const double signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      btVector3 corners[4];
      for (int k = 0; k < 4; ++k) {
        Vector3 corner = Vector3::Zero();
        corner[axis] = side * half[axis];
        corner[u] = signs[k][0] * half[u];
        corner[v] = signs[k][1] * half[v];
        corners[side > 0.0 ? k : 3 - k] = toBullet(corner);
      }
      mesh->addTriangle(corners[0], corners[1], corners[2]);
      mesh->addTriangle(corners[0], corners[2], corners[3]);
    }
  }
  auto shape = std::make_unique<btBvhTriangleMeshShape>(mesh.get(), true);
  world.meshes.push_back(std::move(mesh));
  return shape;
}

struct Expected {
  Vector3 local;    // query point, body frame
  double distance;  // signed, m
  Vector3 surface;  // closest surface point, body frame
  Vector3 normal;   // body frame
};

void checkClosest(BulletObstacles& obstacles, int index, const btTransform& placement,
                  const std::vector<Expected>& cases, double tolerance) {
  for (const Expected& expected : cases) {
    INFO("local point " << expected.local.transpose());
    ObstacleContact contact;
    contact.particle = 7;
    REQUIRE(obstacles.closestPoint(index, apply(placement, expected.local), 0.0, contact));
    CHECK(contact.particle == 7);
    CHECK(contact.obstacle == index);
    CHECK(contact.distance == Approx(expected.distance).margin(tolerance));
    CHECK((contact.point - apply(placement, expected.surface)).norm() < tolerance);
    CHECK((contact.normal - rotate(placement, expected.normal.normalized())).norm() < tolerance);
  }
}

std::vector<Expected> boxCases() {
  const double corner = std::sqrt(0.3 * 0.3 + 0.4 * 0.4 + 0.4 * 0.4);
  return {
      {{0.8, 0.1, -0.05}, 0.3, {0.5, 0.1, -0.05}, Vector3::UnitX()},
      {{0.1, -0.5, 0.0}, 0.2, {0.1, -0.3, 0.0}, -Vector3::UnitY()},
      {{0.8, 0.7, 0.0}, 0.5, {0.5, 0.3, 0.0}, {0.6, 0.8, 0.0}},
      {{-0.8, -0.7, 0.6}, corner, {-0.5, -0.3, 0.2}, {-0.3, -0.4, 0.4}},
      {{0.4, 0.1, 0.05}, -0.1, {0.5, 0.1, 0.05}, Vector3::UnitX()},
      {{0.0, -0.05, -0.15}, -0.05, {0.0, -0.05, -0.2}, -Vector3::UnitZ()},
  };
}

// A particle set with the topology of a grid sheet of resolution^2 particles.
std::shared_ptr<const ClothAsset> gridAsset(int resolution) {
  return ClothAsset::fromMesh(
      largesteps::cloth::makeGridSheet(resolution, 1.0, 1.0, Vector3::Zero(), Vector3::UnitZ()));
}

// Grid positions over [-half, half]^2 in x and z at height height(x, z).
template <typename Height>
Vector gridPositions(int resolution, double half, Height height) {
  Vector positions(3 * resolution * resolution);
  for (int j = 0; j < resolution; ++j) {
    for (int i = 0; i < resolution; ++i) {
      const double x = -half + 2.0 * half * i / (resolution - 1);
      const double z = -half + 2.0 * half * j / (resolution - 1);
      positions.segment<3>(3 * (j * resolution + i)) = Vector3(x, height(x, z), z);
    }
  }
  return positions;
}

// The deepest obstacle within detection of each particle, one closestPoint at a time.
std::vector<ObstacleContact> bruteForce(BulletObstacles& obstacles, const Vector& positions,
                                        double time, double detectionFactor) {
  std::vector<ObstacleContact> result;
  for (Index particle = 0; particle < positions.size() / 3; ++particle) {
    ObstacleContact best;
    best.distance = INFINITY;
    for (int index = 0; index < obstacles.obstacleCount(); ++index) {
      ObstacleContact contact;
      contact.particle = particle;
      if (obstacles.closestPoint(index, positions.segment<3>(3 * particle), time, contact) &&
          contact.distance < detectionFactor * contact.thickness &&
          contact.distance < best.distance) {
        best = contact;
      }
    }
    if (std::isfinite(best.distance)) {
      result.push_back(best);
    }
  }
  return result;
}

void compareContacts(const std::vector<ObstacleContact>& found,
                     const std::vector<ObstacleContact>& expected) {
  REQUIRE(found.size() == expected.size());
  for (std::size_t k = 0; k < found.size(); ++k) {
    INFO("contact " << k << " of particle " << expected[k].particle);
    REQUIRE(found[k].particle == expected[k].particle);
    CHECK(found[k].obstacle == expected[k].obstacle);
    CHECK(found[k].distance == Approx(expected[k].distance).margin(1e-9));
    CHECK((found[k].normal - expected[k].normal).norm() < 1e-9);
    CHECK((found[k].point - expected[k].point).norm() < 1e-9);
    CHECK(found[k].thickness == expected[k].thickness);
    CHECK(found[k].friction == expected[k].friction);
    if (k > 0) {
      CHECK(found[k - 1].particle < found[k].particle);
    }
  }
}

// A cloth of one triangle at a, b, c: edges (0, 1), (0, 2), (1, 2).
std::shared_ptr<const ClothAsset> triangleAsset() {
  TriangleMesh mesh;
  mesh.positions = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0)};
  mesh.triangles = {{0, 1, 2}};
  mesh.restCoordinates = {{Vector2(0, 0), Vector2(1, 0), Vector2(0, 1)}};
  return ClothAsset::fromMesh(mesh);
}

Vector triangle(const Vector3& a, const Vector3& b, const Vector3& c) {
  Vector positions(9);
  positions << a, b, c;
  return positions;
}

}  // namespace

TEST_CASE("box: closest points are the user's box, with any margin", "[bullet]") {
  for (const btTransform& placement : placements()) {
    for (const float margin : {0.04f, 0.0f, 0.1f}) {
      TestWorld world;
      auto shape = std::make_unique<btBoxShape>(btVector3(0.5f, 0.3f, 0.2f));
      shape->setMargin(margin);
      BulletObstacles obstacles(world.world);
      const int index = obstacles.add(world.add(std::move(shape), placement), {});
      obstacles.beginFrame(0.0);
      checkClosest(obstacles, index, placement, boxCases(), 2e-6);
    }
  }
}

TEST_CASE("sphere, capsule and plane closest points", "[bullet]") {
  for (const btTransform& placement : placements()) {
    SECTION("sphere") {
      TestWorld world;
      BulletObstacles obstacles(world.world);
      const int index =
          obstacles.add(world.add(std::make_unique<btSphereShape>(0.4f), placement), {});
      checkClosest(obstacles, index, placement,
                   {{{0.0, 1.0, 0.0}, 0.6, {0.0, 0.4, 0.0}, Vector3::UnitY()},
                    {{0.3, 0.0, -0.4}, 0.1, {0.24, 0.0, -0.32}, {0.6, 0.0, -0.8}},
                    {{0.1, 0.0, 0.0}, -0.3, {0.4, 0.0, 0.0}, Vector3::UnitX()}},
                   2e-6);
    }
    SECTION("capsules along x, y and z") {
      for (int up = 0; up < 3; ++up) {
        INFO("up axis " << up);
        TestWorld world;
        std::unique_ptr<btCollisionShape> shape;
        if (up == 0) {
          shape = std::make_unique<btCapsuleShapeX>(0.2f, 1.0f);
        }
        if (up == 1) {
          shape = std::make_unique<btCapsuleShape>(0.2f, 1.0f);
        }
        if (up == 2) {
          shape = std::make_unique<btCapsuleShapeZ>(0.2f, 1.0f);
        }
        const Vector3 axis = Vector3::Unit(up);
        const Vector3 side = Vector3::Unit((up + 2) % 3);
        BulletObstacles obstacles(world.world);
        const int index = obstacles.add(world.add(std::move(shape), placement), {});
        checkClosest(
            obstacles, index, placement,
            {{0.5 * side + 0.3 * axis, 0.3, 0.2 * side + 0.3 * axis, side},
             {0.9 * axis, 0.2, 0.7 * axis, axis},
             {0.3 * side - 0.9 * axis, 0.3, 0.12 * side - 0.66 * axis, 0.6 * side - 0.8 * axis},
             {0.1 * side - 0.2 * axis, -0.1, 0.2 * side - 0.2 * axis, side}},
            2e-6);
      }
    }
    SECTION("cylinders along x, y and z, sharp rims") {
      for (int up = 0; up < 3; ++up) {
        INFO("up axis " << up);
        TestWorld world;
        std::unique_ptr<btCollisionShape> shape;
        if (up == 0) {
          shape = std::make_unique<btCylinderShapeX>(btVector3(0.5f, 0.3f, 0.3f));
        }
        if (up == 1) {
          shape = std::make_unique<btCylinderShape>(btVector3(0.3f, 0.5f, 0.3f));
        }
        if (up == 2) {
          shape = std::make_unique<btCylinderShapeZ>(btVector3(0.3f, 0.3f, 0.5f));
        }
        const Vector3 axis = Vector3::Unit(up);
        const Vector3 side = Vector3::Unit((up + 2) % 3);
        BulletObstacles obstacles(world.world);
        const int index = obstacles.add(world.add(std::move(shape), placement), {});
        checkClosest(
            obstacles, index, placement,
            {{0.6 * side + 0.1 * axis, 0.3, 0.3 * side + 0.1 * axis, side},
             {0.1 * side - 0.8 * axis, 0.3, 0.1 * side - 0.5 * axis, -axis},
             {0.6 * side + 0.9 * axis, 0.5, 0.3 * side + 0.5 * axis, 0.6 * side + 0.8 * axis},
             {0.25 * side, -0.05, 0.3 * side, side},
             {0.05 * side + 0.45 * axis, -0.05, 0.05 * side + 0.5 * axis, axis}},
            2e-6);
      }
    }
    SECTION("plane") {
      TestWorld world;
      BulletObstacles obstacles(world.world);
      const int index = obstacles.add(
          world.add(std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), 0.5f), placement), {});
      checkClosest(obstacles, index, placement,
                   {{{1.0, 2.0, 3.0}, 1.5, {1.0, 0.5, 3.0}, Vector3::UnitY()},
                    {{-2.0, 0.0, 0.0}, -0.5, {-2.0, 0.5, 0.0}, Vector3::UnitY()}},
                   5e-6);
    }
  }
}

TEST_CASE("general convex shapes go through GJK and EPA", "[bullet]") {
  for (const btTransform& placement : placements()) {
    SECTION("cone without margin") {
      TestWorld world;
      auto cone = std::make_unique<btConeShape>(0.5f, 1.0f);  // apex at y = 0.5, base at -0.5
      cone->setMargin(0.0f);
      BulletObstacles obstacles(world.world);
      const int index = obstacles.add(world.add(std::move(cone), placement), {});
      // The side line runs from the apex (0, 0.5) to the rim (0.5, -0.5) in the (r, y) plane.
      const Vector3 along = Vector3(0.5, -1.0, 0.0).normalized();
      const Vector3 onSide = Vector3(0.0, 0.5, 0.0) + along.dot(Vector3(0.6, -0.5, 0.0)) * along;
      checkClosest(obstacles, index, placement,
                   {{{0.0, -0.7, 0.1}, 0.2, {0.0, -0.5, 0.1}, -Vector3::UnitY()},
                    {{0.0, 0.8, 0.0}, 0.3, {0.0, 0.5, 0.0}, Vector3::UnitY()},
                    {{0.6, 0.0, 0.0},
                     (Vector3(0.6, 0.0, 0.0) - onSide).norm(),
                     onSide,
                     Vector3(1.0, 0.5, 0.0)},
                    {{0.05, -0.45, 0.0}, -0.05, {0.05, -0.5, 0.0}, -Vector3::UnitY()}},
                   2e-4);
    }
    SECTION("convex hull without margin") {
      TestWorld world;
      auto hull = std::make_unique<btConvexHullShape>();
      for (int corner = 0; corner < 8; ++corner) {
        hull->addPoint(btVector3((corner & 1) ? 0.5f : -0.5f, (corner & 2) ? 0.3f : -0.3f,
                                 (corner & 4) ? 0.2f : -0.2f));
      }
      hull->setMargin(0.0f);
      BulletObstacles obstacles(world.world);
      const int index = obstacles.add(world.add(std::move(hull), placement), {});
      checkClosest(obstacles, index, placement, boxCases(), 2e-4);
    }
  }
}

TEST_CASE("triangle mesh and compound closest points", "[bullet]") {
  for (const btTransform& placement : placements()) {
    SECTION("closed mesh box: outside and inside by the winding") {
      TestWorld world;
      BulletObstacles obstacles(world.world);
      const int index =
          obstacles.add(world.add(boxMesh(world, Vector3(0.5, 0.3, 0.2)), placement), {});
      checkClosest(obstacles, index, placement, boxCases(), 2e-6);
      // Far from the surface and deep inside: the exact search still finds it.
      checkClosest(obstacles, index, placement,
                   {{{3.0, 0.0, 0.0}, 2.5, {0.5, 0.0, 0.0}, Vector3::UnitX()},
                    {{0.0, 0.0, 0.01}, -0.19, {0.0, 0.0, 0.2}, Vector3::UnitZ()}},
                   2e-6);
    }
    SECTION("compound of two spheres and a rotated box") {
      TestWorld world;
      auto compound = std::make_unique<btCompoundShape>();
      auto left = std::make_unique<btSphereShape>(0.3f);
      auto right = std::make_unique<btSphereShape>(0.3f);
      auto box = std::make_unique<btBoxShape>(btVector3(0.5f, 0.3f, 0.2f));
      compound->addChildShape(pose(Vector3::UnitZ(), 0.0, Vector3(-0.5, 0, 0)), left.get());
      compound->addChildShape(pose(Vector3::UnitZ(), 0.0, Vector3(0.5, 0, 0)), right.get());
      const btTransform boxPlace = pose(Vector3::UnitY(), 0.5, Vector3(0, 2, 0));
      compound->addChildShape(boxPlace, box.get());
      BulletObstacles obstacles(world.world);
      const int index = obstacles.add(world.add(std::move(compound), placement), {});
      world.shapes.push_back(std::move(left));
      world.shapes.push_back(std::move(right));
      world.shapes.push_back(std::move(box));
      std::vector<Expected> cases = {
          {{1.0, 0.0, 0.0}, 0.2, {0.8, 0.0, 0.0}, Vector3::UnitX()},
          {{-0.5, -0.1, 0.0}, -0.2, {-0.5, -0.3, 0.0}, -Vector3::UnitY()}};
      for (Expected expected : boxCases()) {  // the box child in its own placement
        expected.local = apply(boxPlace, expected.local);
        expected.surface = apply(boxPlace, expected.surface);
        expected.normal = rotate(boxPlace, expected.normal);
        cases.push_back(expected);
      }
      checkClosest(obstacles, index, placement, cases, 2e-6);
    }
  }
}

TEST_CASE("a moving body is where its velocities take it within the frame", "[bullet]") {
  TestWorld world;
  const btTransform start = pose(Vector3(0, 1, 1), 0.4, Vector3(0.2, 1.0, -0.3));
  const Vector3 linear(1.0, -0.5, 0.25);  // m/s
  const Vector3 angular(0.0, 0.0, 2.0);   // rad/s
  btRigidBody* body = world.addMoving(std::make_unique<btBoxShape>(btVector3(0.5f, 0.3f, 0.2f)),
                                      start, linear, angular);
  BulletObstacles obstacles(world.world);
  const int index = obstacles.add(body, {0.02, true});
  obstacles.beginFrame(1.0);

  const btTransform now = obstacles.transformAt(index, 1.0);
  CHECK((fromBullet(now.getOrigin()) - fromBullet(start.getOrigin())).norm() < 1e-6);
  const btTransform later = obstacles.transformAt(index, 1.25);
  const btTransform expected(btQuaternion(btVector3(0, 0, 1), 0.5f) * start.getRotation(),
                             start.getOrigin() + toBullet(0.25 * linear));
  CHECK((fromBullet(later.getOrigin()) - fromBullet(expected.getOrigin())).norm() < 1e-6);
  for (int row = 0; row < 3; ++row) {
    CHECK((fromBullet(later.getBasis()[row]) - fromBullet(expected.getBasis()[row])).norm() < 1e-6);
  }

  // Distances at the later time are against the moved box, and the surface velocity is that
  // of the rigid motion at the closest point.
  for (const Expected& expectedPoint : boxCases()) {
    ObstacleContact contact;
    REQUIRE(obstacles.closestPoint(index, apply(expected, expectedPoint.local), 1.25, contact));
    CHECK(contact.distance == Approx(expectedPoint.distance).margin(2e-6));
    CHECK((contact.point - apply(expected, expectedPoint.surface)).norm() < 2e-6);
    const Vector3 velocity =
        linear + angular.cross(contact.point - fromBullet(expected.getOrigin()));
    CHECK((contact.surfaceVelocity - velocity).norm() < 1e-6);
    CHECK(contact.thickness == 0.02);
  }
  // Before the frame start the body is behind.
  const btTransform earlier = obstacles.transformAt(index, 0.5);
  CHECK((fromBullet(earlier.getOrigin()) - (fromBullet(start.getOrigin()) - 0.5 * linear)).norm() <
        1e-6);
}

TEST_CASE("findContacts returns exactly the particles within the detection distance", "[bullet]") {
  const int resolution = 41;
  const auto asset = gridAsset(resolution);
  const double thickness = 0.02;
  const double factor = 1.25;
  const btTransform tilt = pose(Vector3(1, 0, 1), 0.2, Vector3(0.05, 0.0, -0.02));
  struct Scene {
    const char* name;
    double top;    // height of the shape's top at x = z = 0 without the tilt, m
    double slope;  // of the sheet, so that its particles range from inside to outside, m
    bool tilted;
  };
  // A mesh is searched only within the detection distance (a closed mesh's particles deeper
  // inside are not seen), so its sheet stays within that of the top face.
  for (const Scene scene : {Scene{"plane", 0.0, 0.06, true}, Scene{"box", 0.3, 0.06, true},
                            Scene{"sphere", 0.4, 0.06, true}, Scene{"capsule", 0.2, 0.06, true},
                            Scene{"mesh", 0.3, 0.008, false}, Scene{"cylinder", 0.5, 0.06, true},
                            Scene{"compound", 0.3, 0.06, true}}) {
    DYNAMIC_SECTION(scene.name) {
      TestWorld world;
      std::unique_ptr<btCollisionShape> shape;
      const std::string name = scene.name;
      if (name == "plane") {
        shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), 0.0f);
      }
      if (name == "box") {
        shape = std::make_unique<btBoxShape>(btVector3(0.4f, 0.3f, 0.25f));
      }
      if (name == "sphere") {
        shape = std::make_unique<btSphereShape>(0.4f);
      }
      if (name == "capsule") {
        shape = std::make_unique<btCapsuleShapeX>(0.2f, 0.6f);
      }
      if (name == "mesh") {
        shape = boxMesh(world, Vector3(0.4, 0.3, 0.25));
      }
      if (name == "compound") {  // a box with a ball poking out of its top
        auto compound = std::make_unique<btCompoundShape>();
        auto box = std::make_unique<btBoxShape>(btVector3(0.4f, 0.3f, 0.25f));
        auto ball = std::make_unique<btSphereShape>(0.2f);
        compound->addChildShape(btTransform::getIdentity(), box.get());
        compound->addChildShape(pose(Vector3::UnitY(), 0.0, Vector3(0.3, 0.22, 0.0)), ball.get());
        world.shapes.push_back(std::move(box));
        world.shapes.push_back(std::move(ball));
        shape = std::move(compound);
      }
      if (name == "cylinder") {
        shape = std::make_unique<btCylinderShape>(btVector3(0.3f, 0.5f, 0.3f));
      }
      btRigidBody* body =
          world.add(std::move(shape),
                    scene.tilted ? tilt : pose(Vector3::UnitY(), 0.0, Vector3(0.05, 0.0, -0.02)));
      body->setFriction(0.35f);
      BulletObstacles obstacles(world.world);
      obstacles.add(body, {thickness, true});
      obstacles.beginFrame(0.0);
      for (const double offset : {-0.01, 0.0, 0.015}) {
        const double top = scene.top + offset;
        const double slope = scene.slope;
        const Vector positions = gridPositions(resolution, 0.6, [top, slope](double x, double z) {
          return top + slope * (x + 0.5 * z) / 0.6;
        });
        std::vector<ObstacleContact> contacts;
        std::vector<ContactSpring> springs;
        obstacles.findContacts(*asset, positions, 0.0, factor, contacts, springs);
        const auto expected = bruteForce(obstacles, positions, 0.0, factor);
        INFO("offset " << offset << ": " << expected.size() << " contacts expected");
        CHECK(expected.size() > 20);
        compareContacts(contacts, expected);
        for (const auto& contact : contacts) {
          CHECK(contact.friction == Approx(0.35));
        }
      }
    }
  }
}

TEST_CASE("findContacts: several bodies give each particle its deepest, far bodies nothing",
          "[bullet]") {
  const int resolution = 33;
  const auto asset = gridAsset(resolution);
  TestWorld world;
  BulletObstacles obstacles(world.world);
  const int far = obstacles.add(world.add(std::make_unique<btSphereShape>(0.5f),
                                          pose(Vector3::UnitY(), 0.0, Vector3(100, 0, 0))),
                                {0.05, true});
  obstacles.add(world.add(std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), 0.0f),
                          btTransform::getIdentity()),
                {0.01, true});
  obstacles.add(world.add(std::make_unique<btSphereShape>(0.3f),
                          pose(Vector3::UnitY(), 0.0, Vector3(-0.2, 0.0, 0.1))),
                {0.02, true});
  obstacles.add(world.addMoving(std::make_unique<btBoxShape>(btVector3(0.2f, 0.1f, 0.3f)),
                                pose(Vector3(0, 1, 0), 0.3, Vector3(0.3, 0.2, -0.1)),
                                Vector3(0.0, 1.0, 0.0), Vector3(0.5, 0.0, 0.0)),
                {0.015, true});
  obstacles.beginFrame(2.0);
  const Vector positions = gridPositions(resolution, 0.6, [](double x, double z) {
    return 0.28 + 0.05 * std::sin(5.0 * x) * std::cos(3.0 * z);
  });
  for (const double time : {2.0, 2.02}) {
    std::vector<ObstacleContact> contacts;
    std::vector<ContactSpring> springs;
    obstacles.findContacts(*asset, positions, time, 1.5, contacts, springs);
    const auto expected = bruteForce(obstacles, positions, time, 1.5);
    compareContacts(contacts, expected);
    std::vector<int> seen(static_cast<std::size_t>(obstacles.obstacleCount()), 0);
    for (const auto& contact : contacts) {
      ++seen[static_cast<std::size_t>(contact.obstacle)];
    }
    CHECK(seen[static_cast<std::size_t>(far)] == 0);
    CHECK(seen[2] > 0);
    CHECK(seen[3] > 0);
    for (const auto& spring : springs) {
      CHECK(spring.obstacle != far);
    }
  }
  // Only the far body: nothing at all, and the lists are appended to, never cleared.
  TestWorld farWorld;
  BulletObstacles farOnly(farWorld.world);
  farOnly.add(farWorld.add(std::make_unique<btSphereShape>(0.5f),
                           pose(Vector3::UnitY(), 0.0, Vector3(100, 0, 0))),
              {0.05, true});
  std::vector<ObstacleContact> contacts(1);
  std::vector<ContactSpring> springs(2);
  farOnly.findContacts(*asset, positions, 0.0, 1.25, contacts, springs);
  CHECK(contacts.size() == 1);
  CHECK(springs.size() == 2);
}

TEST_CASE("an edge over a box edge gets a spring when both ends are farther", "[bullet]") {
  const auto asset = triangleAsset();
  for (const btTransform& placement : placements()) {
    for (const bool hull : {false, true}) {
      INFO((hull ? "convex hull (GJK)" : "box"));
      TestWorld world;
      const Vector3 velocity(0.0, -1.0, 0.0);  // m/s, world
      std::unique_ptr<btCollisionShape> shape;
      if (hull) {
        auto points = std::make_unique<btConvexHullShape>();
        for (int corner = 0; corner < 8; ++corner) {
          points->addPoint(btVector3((corner & 1) ? 0.5f : -0.5f, (corner & 2) ? 0.5f : -0.5f,
                                     (corner & 4) ? 0.5f : -0.5f));
        }
        points->setMargin(0.0f);
        shape = std::move(points);
      } else {
        shape = std::make_unique<btBoxShape>(btVector3(0.5f, 0.5f, 0.5f));
      }
      btRigidBody* body = world.addMoving(std::move(shape), placement, velocity, Vector3::Zero());
      BulletObstacles obstacles(world.world);
      const double thickness = 0.02;
      const int index = obstacles.add(body, {thickness, true});
      obstacles.beginFrame(0.0);
      // Ends 4 cm above the top face and 4 cm beside the +x face; the middle 1.41 cm from the edge.
      const Vector positions = triangle(apply(placement, Vector3(0.48, 0.54, 0.1)),
                                        apply(placement, Vector3(0.54, 0.48, 0.1)),
                                        apply(placement, Vector3(0.6, 1.2, 0.1)));
      std::vector<ObstacleContact> contacts;
      std::vector<ContactSpring> springs;
      obstacles.findContacts(*asset, positions, 0.0, 1.25, contacts, springs);
      CHECK(contacts.empty());
      REQUIRE(springs.size() == 1);
      const ContactSpring& spring = springs[0];
      CHECK(spring.count == 2);
      CHECK(spring.particles[0] == 0);
      CHECK(spring.particles[1] == 1);
      CHECK(spring.weights[0] == Approx(0.5).margin(1e-5));
      CHECK(spring.weights[1] == Approx(0.5).margin(1e-5));
      const Vector3 normal = rotate(placement, Vector3(1.0, 1.0, 0.0).normalized());
      CHECK((spring.normal - normal).norm() < 1e-5);
      CHECK(spring.gap == Approx(0.01 * std::sqrt(2.0)).margin(2e-6));
      CHECK(spring.rest == thickness);
      CHECK(spring.obstacleNormalVelocity() == Approx(normal.dot(velocity)).margin(1e-6));
      CHECK(spring.obstacle == index);
      CHECK(spring.stiff);
      // The gap is the spring's own definition: sum w n . x - n . p with p on the box edge.
      const Vector3 edgePoint = apply(placement, Vector3(0.5, 0.5, 0.1));
      const double gap = spring.weights[0] * spring.normal.dot(positions.segment<3>(0)) +
                         spring.weights[1] * spring.normal.dot(positions.segment<3>(3)) -
                         spring.normal.dot(edgePoint);
      CHECK(gap == Approx(spring.gap).margin(2e-6));

      // Farther from the edge than the thickness: no spring.
      const Vector away = triangle(apply(placement, Vector3(0.5, 0.56, 0.1)),
                                   apply(placement, Vector3(0.56, 0.5, 0.1)),
                                   apply(placement, Vector3(0.6, 1.2, 0.1)));
      springs.clear();
      obstacles.findContacts(*asset, away, 0.0, 1.25, contacts, springs);
      CHECK(springs.empty());
      // Parallel over the flat top face: the ends are the nearest points, no spring.
      const Vector flat = triangle(apply(placement, Vector3(-0.2, 0.51, 0.1)),
                                   apply(placement, Vector3(0.2, 0.51, 0.1)),
                                   apply(placement, Vector3(0.0, 0.51, 0.4)));
      springs.clear();
      contacts.clear();
      obstacles.findContacts(*asset, flat, 0.0, 1.25, contacts, springs);
      CHECK(springs.empty());
      CHECK(contacts.size() == 3);
    }
  }
}

TEST_CASE("edge springs over a sphere, a capsule and a cylinder", "[bullet]") {
  const auto asset = triangleAsset();
  for (const btTransform& placement : placements()) {
    for (int kind = 0; kind < 3; ++kind) {
      INFO("shape " << kind);
      TestWorld world;
      std::unique_ptr<btCollisionShape> shape;
      if (kind == 0) {
        shape = std::make_unique<btSphereShape>(0.5f);
      }
      if (kind == 1) {
        shape = std::make_unique<btCapsuleShapeZ>(0.5f, 1.0f);
      }
      if (kind == 2) {
        shape = std::make_unique<btCylinderShapeZ>(btVector3(0.5f, 0.5f, 0.5f));
      }
      BulletObstacles obstacles(world.world);
      obstacles.add(world.add(std::move(shape), placement), {0.025, true});
      // Ends 2.96 cm from the round surface, the middle 2 cm above it.
      const Vector positions = triangle(apply(placement, Vector3(-0.1, 0.52, 0.0)),
                                        apply(placement, Vector3(0.1, 0.52, 0.0)),
                                        apply(placement, Vector3(0.0, 0.9, 0.0)));
      std::vector<ObstacleContact> contacts;
      std::vector<ContactSpring> springs;
      obstacles.findContacts(*asset, positions, 0.0, 1.0, contacts, springs);
      CHECK(contacts.empty());
      REQUIRE(springs.size() == 1);
      CHECK(springs[0].particles[0] == 0);
      CHECK(springs[0].particles[1] == 1);
      CHECK(springs[0].weights[1] == Approx(0.5).margin(1e-6));
      CHECK(springs[0].gap == Approx(0.02).margin(1e-6));
      CHECK((springs[0].normal - rotate(placement, Vector3::UnitY())).norm() < 1e-6);
    }
  }
}

TEST_CASE("checkStep takes the side a fast box came from", "[bullet]") {
  const auto asset = triangleAsset();
  TestWorld world;
  const Vector3 velocity(5.0, 0.0, 0.0);  // m/s
  btRigidBody* body = world.addMoving(std::make_unique<btBoxShape>(btVector3(0.1f, 0.1f, 0.1f)),
                                      pose(Vector3::UnitY(), 0.0, Vector3(-0.3, 0.0, 0.0)),
                                      velocity, Vector3::Zero());
  BulletObstacles obstacles(world.world);
  const int index = obstacles.add(body, {0.01, true});
  obstacles.beginFrame(0.0);
  // The particle at the origin stays; in 0.068 s the box centre moves to x = 0.04, so the
  // particle ends 4 cm past the centre, nearer the trailing face than the one that hit it.
  const Vector positions =
      triangle(Vector3::Zero(), Vector3(0.5, 0.5, 0.0), Vector3(0.5, -0.5, 0.0));
  std::vector<ObstacleContact> entering;
  const int crossing = obstacles.checkStep(*asset, positions, positions, 0.0, 0.068,
                                           std::vector<char>(3, 0), entering);
  REQUIRE(entering.size() == 1);
  CHECK(entering[0].particle == 0);
  CHECK(entering[0].obstacle == index);
  CHECK((entering[0].normal - Vector3::UnitX()).norm() < 1e-6);
  CHECK(entering[0].distance == Approx(0.2).margin(1e-6));
  CHECK((entering[0].point - Vector3(-0.2, 0.0, 0.0)).norm() < 1e-6);
  CHECK((entering[0].surfaceVelocity - velocity).norm() < 1e-6);
  CHECK(crossing == 2);  // the two edges from the particle inside

  // Flagged as in contact already: not reported again; the edges still cross.
  entering.clear();
  CHECK(obstacles.checkStep(*asset, positions, positions, 0.0, 0.068, {1, 0, 0}, entering) == 2);
  CHECK(entering.empty());

  // Inside at the start as well: the end's nearest face.
  entering.clear();
  obstacles.checkStep(*asset, positions, positions, 0.05, 0.018, {0, 0, 0}, entering);
  REQUIRE(entering.size() == 1);
  CHECK((entering[0].normal + Vector3::UnitX()).norm() < 1e-6);
  CHECK(entering[0].distance == Approx(-0.06).margin(1e-6));

  // Ending within the thickness outside (not inside): reported with the start values.
  entering.clear();
  const Vector near =
      triangle(Vector3(0.145, 0.0, 0.0), Vector3(0.5, 0.5, 0.0), Vector3(0.5, -0.5, 0.0));
  CHECK(obstacles.checkStep(*asset, near, near, 0.0, 0.068, {0, 0, 0}, entering) == 0);
  REQUIRE(entering.size() == 1);
  CHECK(entering[0].distance == Approx(0.345).margin(1e-6));
}

TEST_CASE("checkStep counts edges that a thin pole pierces", "[bullet]") {
  const auto asset = triangleAsset();
  TestWorld world;
  BulletObstacles obstacles(world.world);
  obstacles.add(world.add(std::make_unique<btBoxShape>(btVector3(0.02f, 1.0f, 0.02f)),
                          pose(Vector3::UnitX(), 0.3, Vector3(0.0, 0.0, 0.0))),
                {0.005, true});
  obstacles.beginFrame(0.0);
  const Vector start =
      triangle(Vector3(-0.2, 0.5, 0.0), Vector3(0.2, 0.5, 0.0), Vector3(0.0, 0.5, 0.4));
  const Vector end =
      triangle(Vector3(-0.2, 0.0, 0.0), Vector3(0.2, 0.0, 0.0), Vector3(0.0, 0.0, 0.4));
  std::vector<ObstacleContact> entering;
  CHECK(obstacles.checkStep(*asset, start, end, 0.0, 0.01, {0, 0, 0}, entering) == 1);
  CHECK(entering.empty());
  CHECK(obstacles.checkStep(*asset, start, start, 0.0, 0.01, {0, 0, 0}, entering) == 0);
}

TEST_CASE("checkStep counts the edges through the inside as a sampled brute force does",
          "[bullet]") {
  const int resolution = 21;
  const auto asset = gridAsset(resolution);
  TestWorld world;
  BulletObstacles obstacles(world.world);
  obstacles.add(world.add(std::make_unique<btSphereShape>(0.25f),
                          pose(Vector3::UnitY(), 0.0, Vector3(-0.3, 0.0, 0.1))),
                {0.01, true});
  obstacles.add(world.add(std::make_unique<btBoxShape>(btVector3(0.15f, 0.1f, 0.2f)),
                          pose(Vector3(1, 1, 0), 0.6, Vector3(0.25, 0.02, -0.2))),
                {0.01, true});
  obstacles.add(world.addMoving(std::make_unique<btCapsuleShapeX>(0.05f, 0.5f),
                                pose(Vector3::UnitY(), 0.4, Vector3(0.1, -0.1, 0.35)),
                                Vector3(0.0, 2.0, 0.0), Vector3::Zero()),
                {0.01, true});
  obstacles.add(world.add(std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), -0.1f),
                          btTransform::getIdentity()),
                {0.01, true});
  obstacles.beginFrame(0.0);
  const Vector end = gridPositions(resolution, 0.6, [](double x, double z) {
    return 0.08 * std::sin(4.0 * x + 1.0) + 0.06 * std::cos(5.0 * z);
  });
  const double stepSize = 0.05;
  // Sampled: the smallest signed distance over 200 points of each edge.
  int surely = 0;    // some sample deeper than 1e-3 m
  int possibly = 0;  // some sample deeper than -1e-3 m (within 1 mm outside)
  for (const auto& edge : asset->edges()) {
    double lowest = INFINITY;
    for (int k = 0; k <= 200; ++k) {
      const double s = k / 200.0;
      const Vector3 point =
          (1.0 - s) * end.segment<3>(3 * edge[0]) + s * end.segment<3>(3 * edge[1]);
      for (int index = 0; index < obstacles.obstacleCount(); ++index) {
        ObstacleContact contact;
        REQUIRE(obstacles.closestPoint(index, point, stepSize, contact));
        lowest = std::min(lowest, contact.distance);
      }
    }
    surely += lowest < -1e-3 ? 1 : 0;
    possibly += lowest < 1e-3 ? 1 : 0;
  }
  // From 2 m above, clear of every body (the particles' paths through them are particle
  // contacts, not counted here).
  Vector start = end;
  for (Eigen::Index p = 0; p < start.size() / 3; ++p) start[3 * p + 1] += 2.0;
  std::vector<ObstacleContact> entering;
  const std::vector<char> none(end.size() / 3, 0);
  const int crossing = obstacles.checkStep(*asset, start, end, 0.0, stepSize, none, entering);
  INFO("sampled: " << surely << " surely, " << possibly << " possibly");
  CHECK(surely > 20);
  CHECK(crossing >= surely);
  CHECK(crossing <= possibly);
  // Edges already through at the start did not cross in this step: a smaller step cannot clear
  // them (their contact springs push them out), so they are not counted; only those the moving
  // capsule (0.1 m over the step) came onto are.
  const int stillCounted = obstacles.checkStep(*asset, end, end, 0.0, stepSize, none, entering);
  CHECK(stillCounted > 0);
  CHECK(stillCounted < surely / 4);
}

TEST_CASE("countPenetrations counts particles inside the shapes themselves", "[bullet]") {
  const int resolution = 25;
  TestWorld world;
  BulletObstacles obstacles(world.world);
  obstacles.add(world.add(std::make_unique<btSphereShape>(0.3f),
                          pose(Vector3::UnitY(), 0.0, Vector3(-0.2, 0.0, 0.0))),
                {0.05, true});
  obstacles.add(world.add(boxMesh(world, Vector3(0.2, 0.2, 0.2)),
                          pose(Vector3(1, 1, 0), 0.4, Vector3(0.3, 0.05, 0.1))),
                {0.01, true});
  obstacles.add(world.addMoving(std::make_unique<btCapsuleShape>(0.1f, 0.4f),
                                pose(Vector3::UnitZ(), 1.2, Vector3(0.0, 0.0, -0.4)),
                                Vector3(0.0, 0.0, 2.0), Vector3::Zero()),
                {0.01, true});
  obstacles.beginFrame(0.0);
  const Vector positions =
      gridPositions(resolution, 0.6, [](double x, double z) { return 0.1 * x + 0.05 * z; });
  for (const double time : {0.0, 0.1}) {
    int expected = 0;
    for (Index particle = 0; particle < resolution * resolution; ++particle) {
      for (int index = 0; index < obstacles.obstacleCount(); ++index) {
        ObstacleContact contact;
        REQUIRE(obstacles.closestPoint(index, positions.segment<3>(3 * particle), time, contact));
        if (contact.distance < -1e-6) {
          ++expected;
          break;
        }
      }
    }
    INFO("time " << time);
    CHECK(expected > 30);
    CHECK(obstacles.countPenetrations(positions, time) == expected);
  }
  const Vector above = gridPositions(resolution, 0.6, [](double, double) { return 0.5; });
  CHECK(obstacles.countPenetrations(above, 0.0) == 0);
}

TEST_CASE("impulses move coupled dynamic bodies only", "[bullet]") {
  TestWorld world;
  const btTransform placement = pose(Vector3(1, 2, 3), 0.8, Vector3(0.0, 1.0, 0.0));
  const double mass = 2.0;  // kg
  btRigidBody* dynamic =
      world.add(std::make_unique<btBoxShape>(btVector3(0.5f, 0.2f, 0.3f)), placement, mass);
  btRigidBody* uncoupled =
      world.add(std::make_unique<btBoxShape>(btVector3(0.5f, 0.2f, 0.3f)), placement, mass);
  btRigidBody* fixed =
      world.add(std::make_unique<btBoxShape>(btVector3(0.5f, 0.2f, 0.3f)), placement);
  dynamic->setActivationState(ISLAND_SLEEPING);
  BulletObstacles obstacles(world.world);
  const int moved = obstacles.add(dynamic, {0.01, true});
  const int kept = obstacles.add(uncoupled, {0.01, false});
  const int wall = obstacles.add(fixed, {0.01, true});
  obstacles.beginFrame(0.0);

  const Vector3 centre = fromBullet(placement.getOrigin());
  const Vector3 pointA = centre + Vector3(0.3, 0.2, -0.1);
  const Vector3 pointB = centre + Vector3(-0.2, 0.0, 0.25);
  const Vector3 impulseA(0.0, -0.4, 0.1);  // N s
  const Vector3 impulseB(0.2, 0.0, -0.3);
  for (const int index : {moved, kept, wall}) {
    obstacles.addImpulse(index, pointA, impulseA);
    obstacles.addImpulse(index, pointB, impulseB);
  }
  CHECK((obstacles.gatheredImpulse(moved) - (impulseA + impulseB)).norm() < 1e-12);
  const Vector3 angular = (pointA - centre).cross(impulseA) + (pointB - centre).cross(impulseB);
  const btMatrix3x3 inverseInertia = dynamic->getInvInertiaTensorWorld();
  const Vector3 expectedSpin = fromBullet(inverseInertia * toBullet(angular));

  obstacles.applyImpulses();
  CHECK((fromBullet(dynamic->getLinearVelocity()) - (impulseA + impulseB) / mass).norm() < 1e-6);
  CHECK((fromBullet(dynamic->getAngularVelocity()) - expectedSpin).norm() < 1e-5);
  CHECK(expectedSpin.norm() > 0.1);
  CHECK(dynamic->isActive());
  CHECK(fromBullet(uncoupled->getLinearVelocity()).norm() == 0.0);
  CHECK(fromBullet(uncoupled->getAngularVelocity()).norm() == 0.0);
  CHECK(fromBullet(fixed->getLinearVelocity()).norm() == 0.0);
  CHECK(fromBullet(fixed->getAngularVelocity()).norm() == 0.0);
  for (const int index : {moved, kept, wall}) {
    CHECK(obstacles.gatheredImpulse(index).norm() == 0.0);
  }

  // Cleared: a second apply changes nothing.
  const Vector3 before = fromBullet(dynamic->getLinearVelocity());
  obstacles.applyImpulses();
  CHECK((fromBullet(dynamic->getLinearVelocity()) - before).norm() == 0.0);
}

TEST_CASE("registration is checked", "[bullet]") {
  TestWorld world;
  BulletObstacles obstacles(world.world);
  btRigidBody* body = world.add(std::make_unique<btSphereShape>(0.3f), btTransform::getIdentity());
  CHECK_THROWS_AS(obstacles.add(nullptr, {}), std::invalid_argument);
  CHECK_THROWS_AS(obstacles.add(body, {0.0, true}), std::invalid_argument);
  CHECK(obstacles.add(body, {}) == 0);
  CHECK_THROWS_AS(obstacles.add(body, {}), std::invalid_argument);
  CHECK(obstacles.obstacleCount() == 1);
  CHECK(obstacles.object(0) == body);
  CHECK_THROWS_AS(obstacles.object(1), std::out_of_range);
}

// Timing of a 64x64 sheet draped over a sphere (not run by default: ctest runs it only with
// the tag). Prints milliseconds per call.
TEST_CASE("timing: 64x64 sheet draped on a sphere", "[.][timing]") {
  const int resolution = 64;
  const auto asset = gridAsset(resolution);
  TestWorld world;
  BulletObstacles obstacles(world.world);
  const double radius = 0.5;
  const double thickness = 0.01;
  obstacles.add(world.add(std::make_unique<btSphereShape>(static_cast<btScalar>(radius)),
                          btTransform::getIdentity()),
                {thickness, true});
  obstacles.add(world.add(std::make_unique<btStaticPlaneShape>(btVector3(0, 1, 0), -0.6f),
                          btTransform::getIdentity()),
                {thickness, true});
  obstacles.beginFrame(0.0);
  // On the cap of the sphere at 0.8 thickness off the surface, hanging straight down beyond it.
  const Vector positions = gridPositions(resolution, 0.55, [&](double x, double z) {
    const double r2 = x * x + z * z;
    if (r2 < radius * radius) {
      return std::sqrt(radius * radius - r2) + 0.8 * thickness;
    }
    return 0.8 * thickness - 2.0 * (std::sqrt(r2) - radius);
  });
  // The fastest of 20 batches of 25 calls, ms per call: the machine may be shared.
  const auto fastest = [](auto&& call) {
    double best = INFINITY;
    for (int batch = 0; batch < 20; ++batch) {
      const auto begin = std::chrono::steady_clock::now();
      for (int k = 0; k < 25; ++k) {
        call();
      }
      const auto end = std::chrono::steady_clock::now();
      best = std::min(best, std::chrono::duration<double, std::milli>(end - begin).count() / 25);
    }
    return best;
  };
  std::vector<ObstacleContact> contacts;
  std::vector<ContactSpring> springs;
  const auto first = std::chrono::steady_clock::now();
  obstacles.findContacts(*asset, positions, 0.0, 1.25, contacts, springs);  // builds the tree
  const double firstMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - first).count();
  const double findMs = fastest([&] {
    contacts.clear();
    springs.clear();
    obstacles.findContacts(*asset, positions, 0.0, 1.25, contacts, springs);
  });
  std::vector<ObstacleContact> entering;
  const std::vector<char> inContact(static_cast<std::size_t>(resolution * resolution), 0);
  int crossing = 0;
  const double checkMs = fastest([&] {
    entering.clear();
    crossing = obstacles.checkStep(*asset, positions, positions, 0.0, 0.01, inContact, entering);
  });
  int inside = 0;
  const double countMs = fastest([&] { inside = obstacles.countPenetrations(positions, 0.0); });
  std::printf("64x64 on a sphere: the first findContacts (building the tree) %.3f ms\n", firstMs);
  std::printf(
      "64x64 on a sphere: %zu contacts, %zu edge springs; findContacts %.3f ms, "
      "checkStep %.3f ms (%zu entering, %d crossing), countPenetrations %.3f ms (%d)\n",
      contacts.size(), springs.size(), findMs, checkMs, entering.size(), crossing, countMs, inside);
  CHECK(contacts.size() > 2000);
}

TEST_CASE("a pushed body takes the cloth's impulses implicitly, with the cloth's response",
          "[bullet][coupling]") {
  // A light box (0.05 kg) and a response of the cloth several times its mass, at two points off
  // its centre. The implicit update must be backward Euler on the body, (M + R) dV = J + M g h,
  // in its six velocities (R assembled here on our own from the blocks given); the explicit
  // one (the control) is M dV = J + M g h. Bullet then gets the impulse that makes its own
  // velocities change by dV.
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using largesteps::cloth::Matrix3;
  const auto cross = [](const Vector3& d) {
    Matrix3 m;
    m << 0.0, -d.z(), d.y(), d.z(), 0.0, -d.x(), -d.y(), d.x(), 0.0;
    return m;
  };
  const double mass = 0.05;  // kg
  const double h = 0.01;     // s
  const Vector3 startLinear(0.2, -0.5, 0.1), startAngular(0.3, 0.1, -0.2);
  for (const bool implicit : {true, false}) {
    TestWorld world;
    const btTransform placement = pose(Vector3(0.0, 0.0, 1.0), 0.3, Vector3(0.5, 1.0, -0.2));
    btRigidBody* body = world.add(std::make_unique<btBoxShape>(btVector3(0.1f, 0.05f, 0.1f)),
                                  placement, mass);
    body->setLinearVelocity(toBullet(startLinear));
    body->setAngularVelocity(toBullet(startAngular));
    BulletObstacles obstacles(world.world);
    const int index = obstacles.add(body, {0.01, true});
    obstacles.setImplicitCoupling(implicit);
    obstacles.beginFrame(0.0);

    const Vector3 centre = fromBullet(placement.getOrigin());
    const Vector3 point = centre + Vector3(0.08, -0.06, 0.05);
    const Vector3 other = centre + Vector3(-0.07, -0.06, 0.02);
    const Vector3 impulse(0.01, 0.2, -0.03);  // N s, at `point`
    Matrix3 atPoint = 0.3 * Matrix3::Identity();
    atPoint(1, 1) += 0.2;  // kg: 10 times the body's mass along the normal
    const Matrix3 atOther = 0.25 * Matrix3::Identity();
    Matrix3 between = Matrix3::Zero();
    between(1, 1) = -0.05;
    obstacles.addImpulse(index, point, impulse);
    obstacles.addResponse(index, point, point, atPoint);
    obstacles.addResponse(index, other, other, atOther);
    obstacles.addResponse(index, point, other, between);
    obstacles.addResponse(index, other, point, between.transpose());
    obstacles.endStep(h);

    // Expected: B(x) = [I, -[x - c]x] maps (v, w) to the velocity at x.
    const auto mapAt = [&](const Vector3& x) {
      Eigen::Matrix<double, 3, 6> map;
      map << Matrix3::Identity(), -cross(x - centre);
      return map;
    };
    const Matrix6 response = mapAt(point).transpose() * atPoint * mapAt(point) +
                             mapAt(other).transpose() * atOther * mapAt(other) +
                             mapAt(point).transpose() * between * mapAt(other) +
                             mapAt(other).transpose() * between.transpose() * mapAt(point);
    Matrix3 inverseInertia;
    const btMatrix3x3& bulletInverse = body->getInvInertiaTensorWorld();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) inverseInertia(r, c) = double(bulletInverse[r][c]);
    Matrix6 bodyMass = Matrix6::Zero();
    bodyMass.block<3, 3>(0, 0) = mass * Matrix3::Identity();
    bodyMass.block<3, 3>(3, 3) = inverseInertia.inverse();
    const Vector3 weight = mass * h * fromBullet(body->getGravity());
    Vector6 given;
    given << impulse + weight, (point - centre).cross(impulse);
    const Vector6 change = implicit ? Vector6((bodyMass + response).ldlt().solve(given))
                                    : Vector6(bodyMass.ldlt().solve(given));

    // Measured: the body's motion after the step, where the cloth's next step sees it.
    const double later = 0.01;  // s past the step
    const btTransform atStep = obstacles.transformAt(index, h);
    const btTransform atLater = obstacles.transformAt(index, h + later);
    const Vector3 linear = (fromBullet(atLater.getOrigin()) - fromBullet(atStep.getOrigin())) / later;
    const btQuaternion turn = atLater.getRotation() * atStep.getRotation().inverse();
    const Vector3 angular =
        fromBullet(turn.getAxis()) * (double(turn.getAngle()) / later);
    CAPTURE(implicit, linear, angular, change);
    // The explicit scheme moves the body on at its predicted mean over the next step, the end
    // velocity plus half the change; the implicit one at its end velocity.
    const double predicted = implicit ? 1.0 : 1.5;
    CHECK((linear - (startLinear + predicted * change.head<3>())).norm() < 1e-4);
    CHECK((angular - (startAngular + change.tail<3>())).norm() < 1e-3);
    // What Bullet gets moves its body's velocity by the same change.
    CHECK((obstacles.gatheredImpulse(index) - (mass * change.head<3>() - weight)).norm() < 1e-9);
    if (implicit) {
      // The response holds the light body back: along the normal it changes by J / (m + r)
      // about, not J / m.
      CHECK(std::abs(change(1)) < 0.25 * std::abs(given(1)) / mass);
    } else {
      CHECK((obstacles.gatheredImpulse(index) - impulse).norm() < 1e-12);
    }
  }
}

TEST_CASE("a pushed body follows the strain limiter's move of its contacts, in the cloth's view "
          "and in Bullet's at the frame's end",
          "[bullet][coupling]") {
  // A 50 kg box at rest, moved 3 mm up over a step of 1/30 s (ObstacleCollider::moveBody): the
  // cloth's next steps see it 3 mm higher and rising at 9 cm/s; Bullet gets that velocity as
  // an impulse and the move itself from applyMoves. A still box, and the explicit scheme (the
  // comparison, which the limiter does not move), stay where they are.
  const double mass = 50.0, h = 1.0 / 30.0;
  const Vector3 move(0.0, 0.003, 0.0);  // m
  for (const int kind : {0, 1, 2}) {  // pushed and implicit, still, pushed but explicit
    INFO((kind == 0 ? "pushed" : kind == 1 ? "still" : "explicit"));
    TestWorld world;
    const Vector3 start(0.2, 1.0, -0.1);
    btRigidBody* body = world.add(std::make_unique<btBoxShape>(btVector3(0.1f, 0.05f, 0.1f)),
                                  pose(Vector3(0.0, 1.0, 0.0), 0.0, start),
                                  kind == 1 ? 0.0 : mass);
    BulletObstacles obstacles(world.world);
    const int index = obstacles.add(body, {0.01, true});
    obstacles.setImplicitCoupling(kind != 2);
    obstacles.beginFrame(0.0);
    CHECK(obstacles.movesBodies() == (kind != 2));
    obstacles.endStep(h);  // a step with no impulse
    obstacles.moveBody(index, move, h);
    const bool follows = kind == 0;
    // Bullet gets the move's m v (its own gravity it applies itself).
    const Vector3 expected = follows ? Vector3(mass * move / h) : Vector3::Zero();
    CHECK((obstacles.gatheredImpulse(index) - expected).norm() < 1e-6);
    // Where the cloth's next step sees it (Bullet's float pose at the start), and how fast it
    // goes: the step's gravity (the explicit scheme's predicted mean, 1.5 times it) plus v.
    const Vector3 atStep = fromBullet(obstacles.transformAt(index, h).getOrigin());
    const Vector3 later = fromBullet(obstacles.transformAt(index, 2.0 * h).getOrigin());
    const Vector3 rate = (later - atStep) / h;
    const double gravitySteps = kind == 0 ? 1.0 : kind == 2 ? 1.5 : 0.0;
    const Vector3 fall = gravitySteps * h * fromBullet(body->getGravity());
    CHECK((atStep - (start + (follows ? move : Vector3::Zero()))).norm() < 1e-6);
    CHECK((rate - (fall + (follows ? Vector3(move / h) : Vector3::Zero()))).norm() < 1e-5);
    // Bullet's body is moved at the frame's end, before it steps.
    obstacles.applyMoves();
    const Vector3 bullet = fromBullet(body->getCenterOfMassTransform().getOrigin());
    CHECK((bullet - (start + (follows ? move : Vector3::Zero()))).norm() < 1e-6);
  }
}

TEST_CASE("a corner of a box the cloth pushes holds the triangle lying over it, a still box's "
          "does not",
          "[bullet][coupling]") {
  // A triangle 1 cm over a box's corner, across the diagonal, its three particles 20 cm out and
  // so far clear of the box: only a spring from the corner can hold it (README, "Contact": a
  // pushed box's corner crept through such triangles in the hammock). On a still box the
  // tablecloth's rule stands: no spring.
  const auto asset = triangleAsset();
  const double thickness = 0.02;  // m
  const Vector3 corner(0.5, 0.5, 0.5);
  const Vector3 normal = Vector3(1.0, 1.0, 1.0).normalized();
  const Vector3 across = Vector3(1.0, -1.0, 0.0).normalized();
  const Vector3 along = normal.cross(across);
  const Vector3 centre = corner + 0.01 * normal;
  const double out = 0.2;  // m, from the centre to each particle
  const Vector positions =
      triangle(centre + out * across, centre + out * (-0.5 * across + 0.866025 * along),
               centre + out * (-0.5 * across - 0.866025 * along));
  for (const bool pushed : {true, false}) {
    INFO((pushed ? "dynamic, coupled" : "static"));
    TestWorld world;
    btRigidBody* body = world.add(std::make_unique<btBoxShape>(btVector3(0.5f, 0.5f, 0.5f)),
                                  btTransform::getIdentity(), pushed ? 1.0 : 0.0);
    BulletObstacles obstacles(world.world);
    const int index = obstacles.add(body, {thickness, true});
    obstacles.beginFrame(0.0);
    std::vector<ObstacleContact> contacts;
    std::vector<ContactSpring> springs;
    obstacles.findContacts(*asset, positions, 0.0, 1.25, contacts, springs);
    CHECK(contacts.empty());
    const auto faceSprings = std::count_if(springs.begin(), springs.end(),
                                           [](const ContactSpring& s) { return s.count == 3; });
    if (!pushed) {
      CHECK(faceSprings == 0);
      continue;
    }
    REQUIRE(faceSprings == 1);
    const ContactSpring& spring = *std::find_if(
        springs.begin(), springs.end(), [](const ContactSpring& s) { return s.count == 3; });
    CHECK(spring.pushesObstacle);
    CHECK(spring.obstacle == index);
    CHECK(spring.rest == thickness);
    CHECK(spring.gap == Approx(0.01).margin(1e-5));
    CHECK((spring.normal - normal).norm() < 1e-5);
    for (int k = 0; k < 3; ++k) {
      CHECK(spring.weights[static_cast<std::size_t>(k)] == Approx(1.0 / 3.0).margin(1e-5));
    }
  }
}
