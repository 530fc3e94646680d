// The engine's Bullet world (engine/physics_world.h) and the cloth pins riding on its bodies
// (engine/body_attachments.h): keyframed paths, kinematic bodies on their path at frame ends
// with chord velocities inside the frame, dynamic bodies resting on the ground and on each
// other, refused descriptions, the cloth's impulses on coupled bodies, and attached pins that
// end every frame on the body's point.
//
// Bullet is single precision here: anything read back from Bullet is compared to about 1e-5;
// the world's own double poses of kinematic bodies and the cloth's pins to round-off.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "largesteps/cloth/cloth.h"
#include "largesteps/cloth/triangle_mesh.h"
#include "largesteps/engine/body_attachments.h"
#include "largesteps/engine/physics_world.h"

using namespace largesteps;
using Catch::Matchers::Contains;
using cloth::Vector3;
using engine::BodyDescription;
using engine::Keyframe;
using engine::PhysicsWorld;
using engine::Pose;
using engine::ShapeDescription;

namespace {

Eigen::Quaterniond aboutAxis(double angle, const Vector3& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

Vector3 toEigen(const btVector3& v) {
  return Vector3(v.x(), v.y(), v.z());
}

// A path that moves 0.6 m along x and 0.2 m up while turning 90 degrees about a tilted axis
// over 1 s from t = 0, then holds.
engine::Path movingPath() {
  return engine::keyframedPath(
      {Keyframe{0.0, Pose{Vector3(0.0, 1.0, 0.0), Eigen::Quaterniond::Identity()}},
       Keyframe{0.5, Pose{Vector3(0.4, 1.1, 0.0), aboutAxis(0.5, Vector3(0.2, 1.0, 0.1))}},
       Keyframe{1.0, Pose{Vector3(0.6, 1.2, 0.0), aboutAxis(1.5, Vector3(0.2, 1.0, 0.1))}}});
}

void runFrames(PhysicsWorld& world, int frames, double period, double& time) {
  for (int frame = 0; frame < frames; ++frame) {
    world.beginFrame(time, period);
    world.endFrame(time, period);
    time += period;
  }
}

}  // namespace

TEST_CASE("keyframed paths interpolate and hold their ends", "[physics_world]") {
  const Eigen::Quaterniond quarterTurn = aboutAxis(0.5 * std::numbers::pi, Vector3::UnitY());
  const engine::Path path = engine::keyframedPath(
      {Keyframe{1.0, Pose{Vector3(0.0, 0.0, 0.0), Eigen::Quaterniond::Identity()}},
       Keyframe{3.0, Pose{Vector3(2.0, 4.0, -2.0), quarterTurn}},
       Keyframe{4.0, Pose{Vector3(3.0, 4.0, -2.0), quarterTurn}}});

  const Pose middle = path(2.0);
  CHECK((middle.position - Vector3(1.0, 2.0, -1.0)).norm() < 1e-14);
  CHECK(middle.orientation.angularDistance(aboutAxis(0.25 * std::numbers::pi, Vector3::UnitY())) <
        1e-12);
  const Pose quarter = path(1.5);
  CHECK((quarter.position - Vector3(0.5, 1.0, -0.5)).norm() < 1e-14);
  CHECK(quarter.orientation.angularDistance(aboutAxis(0.125 * std::numbers::pi, Vector3::UnitY())) <
        1e-12);
  const Pose third = path(3.5);
  CHECK((third.position - Vector3(2.5, 4.0, -2.0)).norm() < 1e-14);
  CHECK(third.orientation.angularDistance(quarterTurn) < 1e-12);

  // Held outside the keys.
  for (const double before : {-10.0, 0.0, 1.0}) {
    CHECK(path(before).position.norm() == 0.0);
    CHECK(path(before).orientation.angularDistance(Eigen::Quaterniond::Identity()) < 1e-15);
  }
  for (const double after : {4.0, 5.0, 100.0}) {
    CHECK(path(after).position == Vector3(3.0, 4.0, -2.0));
    CHECK(path(after).orientation.angularDistance(quarterTurn) < 1e-15);
  }

  // Slerp takes the short way even when the keys' quaternions have opposite signs.
  Eigen::Quaterniond flipped = quarterTurn;
  flipped.coeffs() *= -1.0;
  const engine::Path shortWay =
      engine::keyframedPath({Keyframe{0.0, Pose{}}, Keyframe{1.0, Pose{Vector3::Zero(), flipped}}});
  CHECK(shortWay(0.5).orientation.angularDistance(
            aboutAxis(0.25 * std::numbers::pi, Vector3::UnitY())) < 1e-12);

  CHECK_THROWS_WITH(engine::keyframedPath({}), Contains("empty"));
  CHECK_THROWS_WITH(engine::keyframedPath({Keyframe{1.0, Pose{}}, Keyframe{0.5, Pose{}}}),
                    Contains("key 1") && Contains("increasing"));
  CHECK_THROWS_WITH(engine::keyframedPath({Keyframe{1.0, Pose{}}, Keyframe{1.0, Pose{}}}),
                    Contains("increasing"));
  Pose zero;
  zero.orientation.coeffs().setZero();
  CHECK_THROWS_WITH(engine::keyframedPath({Keyframe{0.0, zero}}), Contains("orientation"));
}

TEST_CASE("a kinematic box is on its path at frame ends and moves along the chord inside",
          "[physics_world]") {
  PhysicsWorld world;
  const engine::Path path = movingPath();
  const int box =
      world.addBody(BodyDescription::kinematicBox("paddle", Vector3(0.3, 0.05, 0.2), path));
  REQUIRE(world.findBody("paddle") == box);
  REQUIRE(world.findBody("nothing") == -1);
  REQUIRE(world.motion(box) == engine::Motion::Kinematic);
  CHECK(world.poseOf(box).position == path(0.0).position);

  const double period = 1.0 / 30.0;
  double time = 0.0;
  for (int frame = 0; frame < 45; ++frame) {  // 1.5 s: through the motion and the hold
    const Pose start = path(time), end = path(time + period);
    const Vector3 chordVelocity = (end.position - start.position) / period;
    const Eigen::AngleAxisd turn(end.orientation * start.orientation.conjugate());
    const Vector3 chordAngularVelocity = turn.axis() * turn.angle() / period;

    world.beginFrame(time, period);
    const btRigidBody& rigid = world.body(box);
    CHECK((toEigen(rigid.getLinearVelocity()) - chordVelocity).norm() < 1e-5);
    CHECK((toEigen(rigid.getAngularVelocity()) - chordAngularVelocity).norm() < 1e-5);
    CHECK((toEigen(rigid.getWorldTransform().getOrigin()) - start.position).norm() < 1e-6);
    // Inside the frame the world reports the path; the obstacles see the chord from the start.
    const double middle = time + 0.5 * period;
    CHECK((world.poseAt(box, middle).position - path(middle).position).norm() == 0.0);
    const btTransform seen = world.obstacles().transformAt(world.obstacleOf(box), middle);
    CHECK((toEigen(seen.getOrigin()) - (start.position + 0.5 * period * chordVelocity)).norm() <
          1e-5);
    world.endFrame(time, period);
    time += period;

    // At the frame end: exactly on the path in the world's pose, to float in Bullet's.
    const Pose pose = world.poseOf(box);
    CHECK((pose.position - end.position).norm() < 1e-15);
    CHECK(pose.orientation.angularDistance(end.orientation) < 1e-12);
    CHECK((toEigen(rigid.getWorldTransform().getOrigin()) - end.position).norm() < 1e-6);
    const btQuaternion q = rigid.getWorldTransform().getRotation();
    CHECK(Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).angularDistance(end.orientation) < 1e-5);
  }
  CHECK(world.time() == Approx(1.5));
  // Held still after the path ends: no chord velocity.
  world.beginFrame(time, period);
  CHECK(world.body(box).getLinearVelocity().length() < 1e-6);
  CHECK(world.body(box).getAngularVelocity().length() < 1e-6);
  world.endFrame(time, period);
}

TEST_CASE("dynamic boxes fall onto the ground and onto each other and come to rest",
          "[physics_world]") {
  PhysicsWorld world;
  world.addBody(BodyDescription::staticGround("ground"));
  const double half = 0.1;  // m
  const int lower = world.addBody(BodyDescription::dynamicBox("lower", Vector3::Constant(half), 1.0,
                                                              Pose::at(Vector3(0.0, 0.5, 0.0))));
  const int upper = world.addBody(
      BodyDescription::dynamicBox("upper", Vector3::Constant(half), 0.5,
                                  Pose{Vector3(0.02, 1.0, 0.0), aboutAxis(0.3, Vector3::UnitY())}));
  // Another static body to land on: a sphere dropped onto a box table.
  world.addBody(BodyDescription::staticBox("table", Vector3(0.3, 0.25, 0.3),
                                           Pose::at(Vector3(2.0, 0.25, 0.0))));
  const int ball = world.addBody(BodyDescription::dynamicBody(
      "ball", ShapeDescription::sphere(0.05), 0.2, Pose::at(Vector3(2.0, 1.0, 0.0))));

  // Collision is discrete: at the first touch a body may be up to one substep's travel
  // (speed x 1/240 s) inside what it lands on, and is then pushed out without bouncing.
  const auto sinkBound = [](double dropHeight) {
    return std::sqrt(2.0 * 9.81 * dropHeight) * PhysicsWorld::kDefaultMaxSubStep;
  };
  double lowest = 1.0, lowestUpper = 1.0, lowestBall = 1.0, highestAfterLanding = 0.0;
  const double period = 1.0 / 60.0;
  double time = 0.0;
  for (int frame = 0; frame < 150; ++frame) {
    runFrames(world, 1, period, time);
    const double height = world.poseOf(lower).position.y();
    lowest = std::min(lowest, height);
    if (lowest < half + 0.001)
      highestAfterLanding = std::max(highestAfterLanding, height);
    lowestUpper = std::min(lowestUpper, world.poseOf(upper).position.y());
    lowestBall = std::min(lowestBall, world.poseOf(ball).position.y());
  }
  // Resting flat on the ground, never through it, and no hop after the landing.
  CHECK(world.poseOf(lower).position.y() == Approx(half).margin(0.002));
  CHECK(lowest > half - sinkBound(0.4));
  CHECK(highestAfterLanding < half + 0.002);
  CHECK(world.body(lower).getLinearVelocity().length() < 0.01);
  CHECK(world.poseOf(lower).orientation.angularDistance(Eigen::Quaterniond::Identity()) < 0.01);
  // The upper box on the lower one.
  CHECK(world.poseOf(upper).position.y() == Approx(3.0 * half).margin(0.002));
  CHECK(lowestUpper > 3.0 * half - sinkBound(0.6));
  CHECK(world.body(upper).getLinearVelocity().length() < 0.01);
  // The ball on the table top at 0.5 m.
  CHECK(world.poseOf(ball).position.y() == Approx(0.55).margin(0.002));
  CHECK(lowestBall > 0.55 - sinkBound(0.45));
  // poseAt inside a frame follows the frame-start velocities (a body in flight).
  const int thrown = world.addBody(BodyDescription::dynamicBody(
      "thrown", ShapeDescription::capsule(0.05, 0.1), 1.0, Pose::at(Vector3(-3.0, 2.0, 0.0))));
  world.body(thrown).setLinearVelocity(btVector3(1.0, 2.0, 0.5));
  world.body(thrown).setAngularVelocity(btVector3(0.0, 3.0, 1.0));
  world.beginFrame(time, period);
  const Pose flying = world.poseAt(thrown, time + 0.5 * period);
  CHECK((flying.position - Vector3(-3.0 + 0.5 * period, 2.0 + period, 0.25 * period)).norm() <
        1e-5);
  const btTransform seen =
      world.obstacles().transformAt(world.obstacleOf(thrown), time + 0.5 * period);
  CHECK((toEigen(seen.getOrigin()) - flying.position).norm() < 1e-5);
  const btQuaternion q = seen.getRotation();
  CHECK(Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).angularDistance(flying.orientation) < 1e-4);
  world.endFrame(time, period);
}

TEST_CASE("bad body descriptions are refused with the body and the field named",
          "[physics_world]") {
  PhysicsWorld world;
  world.addBody(BodyDescription::staticGround("ground"));

  const auto refused = [&](const BodyDescription& body, const std::string& field) {
    INFO("field " << field);
    CHECK_THROWS_AS(world.addBody(body), std::invalid_argument);
    CHECK_THROWS_WITH(world.addBody(body), Contains(body.name) && Contains(field));
  };
  refused(BodyDescription::dynamicBox("crate", Vector3::Constant(0.1), 0.0), "mass");
  refused(BodyDescription::dynamicBox("crate", Vector3::Constant(0.1), -1.0), "mass");
  refused(BodyDescription::dynamicBox("crate", Vector3(0.1, -0.1, 0.1), 1.0), "halfExtents");
  refused(BodyDescription::staticBox("shelf",
                                     Vector3(0.1, std::numeric_limits<double>::quiet_NaN(), 0.1)),
          "halfExtents");
  refused(BodyDescription::staticBody("ball", ShapeDescription::sphere(0.0)), "radius");
  refused(BodyDescription::staticBody("pill", ShapeDescription::capsule(0.1, -0.5)), "halfHeight");
  refused(BodyDescription::staticBody("floor", ShapeDescription::plane(Vector3::Zero())), "normal");
  refused(BodyDescription::dynamicBody("floor", ShapeDescription::plane(Vector3::UnitY()), 1.0),
          "shape.kind");
  const ShapeDescription tetrahedron = ShapeDescription::triangleMesh(
      {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0), Vector3(0, 0, 1)},
      {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  refused(BodyDescription::dynamicBody("rock", tetrahedron, 1.0), "shape.kind");
  ShapeDescription outOfRange = tetrahedron;
  outOfRange.triangles[2] = {0, 3, 4};
  refused(BodyDescription::staticBody("rock", outOfRange), "shape.triangles[2]");
  ShapeDescription degenerate = tetrahedron;
  degenerate.triangles[1] = {0, 1, 1};
  refused(BodyDescription::staticBody("rock", degenerate), "shape.triangles[1]");
  refused(BodyDescription::kinematicBox("paddle", Vector3::Constant(0.1), engine::Path{}), "path");
  BodyDescription thin = BodyDescription::staticBox("plank", Vector3::Constant(0.1));
  thin.thickness = 0.0;
  refused(thin, "thickness");
  BodyDescription slippery = BodyDescription::staticBox("plank", Vector3::Constant(0.1));
  slippery.friction = -0.1;
  refused(slippery, "friction");
  BodyDescription turned = BodyDescription::staticBox("plank", Vector3::Constant(0.1));
  turned.pose.orientation.coeffs().setZero();
  refused(turned, "pose");
  BodyDescription spinning = BodyDescription::dynamicBox("top", Vector3::Constant(0.1), 1.0);
  spinning.angularVelocity.x() = std::numeric_limits<double>::infinity();
  refused(spinning, "angularVelocity");
  refused(BodyDescription::staticGround("ground", 1.0), "name");

  BodyDescription unnamed = BodyDescription::staticBox("", Vector3::Constant(0.1));
  CHECK_THROWS_WITH(world.addBody(unnamed), Contains("body #1") && Contains("name"));
  // Nothing refused was added; a good mesh is accepted.
  CHECK(world.bodyCount() == 1);
  CHECK(world.addBody(BodyDescription::staticBody("rock", tetrahedron)) == 1);
  CHECK_THROWS_AS(world.body(2), std::out_of_range);
  CHECK_THROWS_AS(world.poseAt(-1, 0.0), std::out_of_range);
  // Bodies are added between frames.
  world.beginFrame(0.0, 0.1);
  CHECK_THROWS_AS(world.addBody(BodyDescription::staticBox("late", Vector3::Constant(0.1))),
                  std::logic_error);
  world.endFrame(0.0, 0.1);
}

TEST_CASE("the cloth's impulses move coupled dynamic bodies only", "[physics_world]") {
  PhysicsWorld world(Vector3::Zero());  // no gravity: the impulse is the only change
  const double mass = 2.0;              // kg
  const int coupled = world.addBody(BodyDescription::dynamicBox(
      "coupled", Vector3::Constant(0.1), mass, Pose::at(Vector3(0.0, 0.0, 0.0))));
  BodyDescription loose = BodyDescription::dynamicBox("uncoupled", Vector3::Constant(0.1), mass,
                                                      Pose::at(Vector3(2.0, 0.0, 0.0)));
  loose.coupled = false;
  const int uncoupled = world.addBody(loose);
  const engine::Path path = movingPath();
  const int paddle =
      world.addBody(BodyDescription::kinematicBox("paddle", Vector3::Constant(0.1), path));

  const Vector3 impulse(1.0, 0.5, -0.25);  // N s
  const double period = 1.0 / 60.0;
  world.beginFrame(0.0, period);
  for (const int body : {coupled, uncoupled, paddle}) {
    world.obstacles().addImpulse(world.obstacleOf(body), world.poseAt(body, 0.0).position, impulse);
  }
  world.endFrame(0.0, period);

  CHECK((toEigen(world.body(coupled).getLinearVelocity()) - impulse / mass).norm() < 1e-5);
  CHECK(world.body(coupled).getAngularVelocity().length() < 1e-5);  // pushed at its centre
  // The impulse is spread evenly over the frame's n substeps, as the cloth gave it: 1/n before
  // each, so the body covers (n + 1) / (2 n) of what one impulse at the start would give.
  const int substeps = static_cast<int>(std::ceil(period / world.maxSubStep() - 1e-9));
  const double share = (substeps + 1.0) / (2.0 * substeps);
  CHECK((world.poseOf(coupled).position - share * period * impulse / mass).norm() < 1e-5);
  CHECK(world.body(uncoupled).getLinearVelocity().length() == 0.0);
  CHECK(world.poseOf(uncoupled).position == Vector3(2.0, 0.0, 0.0));
  CHECK((world.poseOf(paddle).position - path(period).position).norm() < 1e-15);
  // The impulses were used up: the next frame changes nothing.
  world.beginFrame(period, period);
  world.endFrame(period, period);
  CHECK((toEigen(world.body(coupled).getLinearVelocity()) - impulse / mass).norm() < 1e-5);
}

TEST_CASE("an impulse wakes a dynamic body that Bullet put to sleep", "[physics_world]") {
  PhysicsWorld world;
  world.addBody(BodyDescription::staticGround("ground"));
  const double mass = 1.0;
  const int box = world.addBody(BodyDescription::dynamicBox("box", Vector3::Constant(0.1), mass,
                                                            Pose::at(Vector3(0.0, 0.1, 0.0))));
  double time = 0.0;
  const double period = 1.0 / 60.0;
  runFrames(world, 240, period, time);  // Bullet deactivates a body at rest for 2 s
  REQUIRE(world.body(box).getActivationState() == ISLAND_SLEEPING);

  world.beginFrame(time, period);
  world.obstacles().addImpulse(world.obstacleOf(box), world.poseOf(box).position,
                               Vector3(mass * 1.0, 0.0, 0.0));  // 1 m/s along x
  world.endFrame(time, period);
  // Less the ground's friction over one frame (mu 0.25: Bullet multiplies the two bodies').
  const double speed = world.body(box).getLinearVelocity().x();
  CHECK(speed > 0.9);
  CHECK(speed <= 1.0 + 1e-6);
}

TEST_CASE("attached pins end every frame on the moving body's point", "[physics_world][attach]") {
  PhysicsWorld world;
  const engine::Path path = movingPath();
  const int bar =
      world.addBody(BodyDescription::kinematicBox("bar", Vector3(0.25, 0.02, 0.02), path));

  // A 0.4 m sheet hanging down from the bar, its top row (v = 0) on the bar's axis.
  const int resolution = 8;
  const cloth::TriangleMesh mesh =
      cloth::makeGridSheet(resolution, 0.4, 0.4, Vector3(-0.2, 1.0, 0.0), -Vector3::UnitY());
  cloth::ClothSettings settings;
  settings.threads = 1;
  cloth::Cloth cape(cloth::ClothAsset::fromMesh(mesh), settings);
  engine::BodyAttachments attachments;
  for (cloth::Index i = 0; i < resolution; ++i)
    attachments.attach(cape, i, bar, world);
  REQUIRE(attachments.count() == resolution);
  REQUIRE(cape.constraints().size() == static_cast<std::size_t>(resolution));

  // Refused: a particle already pinned, one out of range, a body that is not there, a
  // second cloth.
  CHECK_THROWS_AS(attachments.attach(cape, 0, bar, world), std::invalid_argument);
  CHECK_THROWS_AS(attachments.attach(cape, 64, bar, world), std::invalid_argument);
  CHECK_THROWS_AS(attachments.attach(cape, 9, 1, world), std::invalid_argument);
  cloth::Cloth other(cloth::ClothAsset::fromMesh(mesh), settings);
  CHECK_THROWS_AS(attachments.attach(other, 9, bar, world), std::invalid_argument);

  const double period = 1.0 / 30.0;
  double time = 0.0;
  double worst = 0.0;
  for (int frame = 0; frame < 45; ++frame) {  // through the motion and 0.5 s of hold
    world.beginFrame(time, period);
    attachments.update(cape, world, time, period);
    const cloth::FrameProfile profile = cape.advance(period);
    REQUIRE_FALSE(profile.failed);
    world.endFrame(time, period);
    time += period;
    const Pose end = path(time);
    for (const auto& attachment : attachments.attachments()) {
      const Vector3 point = end.toWorld(attachment.localPoint);
      const Vector3 x = cloth::particle(cape.state().positions, attachment.particle);
      worst = std::max(worst, (x - point).norm());
      const cloth::ParticleConstraint& pin = cape.constraints()[attachment.constraint];
      REQUIRE(pin.particle == attachment.particle);
      worst = std::max(worst, (pin.anchor - point).norm());
    }
  }
  CHECK(worst < 1e-12);
  // The bar turned 1.5 rad about a tilted axis: the points really went round with it.
  const Vector3 firstEnd = path(time).toWorld(attachments.attachments().front().localPoint);
  CHECK((firstEnd - mesh.positions[0]).norm() > 0.3);
  // The cloth below hangs without blowing up.
  CHECK(cape.state().positions.allFinite());
  CHECK(cape.maxStrain() < 0.2);
}
