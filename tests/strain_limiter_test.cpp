// Strain limiting (cloth/strain_limiter.h): stretch and compression taken back to the
// material's bounds, with momentum, pins and contacts kept, alone and inside the stepper.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "largesteps/cloth/strain_limiter.h"
#include "largesteps/cloth/triangle_mesh.h"
#include "scene_test_support.h"

using namespace largesteps;

namespace {

constexpr double kStep = 1.0 / 30.0;  // s
const cloth::StrainBounds kBounds{0.10, 0.10};

// A free 1 m sheet of `resolution` x `resolution` particles in the x-z plane, at rest.
struct Sheet {
  std::shared_ptr<const cloth::ClothAsset> asset;
  std::vector<double> masses;
  cloth::ClothState state;
};

Sheet makeSheet(int resolution) {
  Sheet sheet;
  sheet.asset = cloth::ClothAsset::fromMesh(cloth::makeGridSheet(
      resolution, 1.0, 1.0, cloth::Vector3::Zero(), cloth::Vector3::UnitZ()));
  const cloth::Index n = sheet.asset->particleCount();
  sheet.state.positions.resize(3 * n);
  sheet.state.velocities.setZero(3 * n);
  for (cloth::Index i = 0; i < n; ++i) {
    cloth::particle(sheet.state.positions, i) = sheet.asset->restPositions()[i];
    sheet.masses.push_back(0.1 * sheet.asset->lumpedAreas()[i]);
  }
  return sheet;
}

double largestStrain(const Sheet& sheet) {
  double strain = 0.0;
  for (const cloth::TriangleConstants& triangle : sheet.asset->triangles()) {
    const auto [wu, wv] = cloth::deformationGradient(triangle, sheet.state.positions);
    strain = std::max({strain, std::abs(wu.norm() - 1.0), std::abs(wv.norm() - 1.0)});
  }
  return strain;
}

cloth::Vector3 linearMomentum(const Sheet& sheet) {
  cloth::Vector3 sum = cloth::Vector3::Zero();
  for (std::size_t i = 0; i < sheet.masses.size(); ++i)
    sum += sheet.masses[i] * cloth::particle(sheet.state.velocities, cloth::Index(i));
  return sum;
}

cloth::Vector3 angularMomentum(const Sheet& sheet) {
  cloth::Vector3 sum = cloth::Vector3::Zero();
  for (std::size_t i = 0; i < sheet.masses.size(); ++i) {
    const auto k = cloth::Index(i);
    sum += sheet.masses[i] * cloth::Vector3(cloth::particle(sheet.state.positions, k))
                                 .cross(cloth::Vector3(cloth::particle(sheet.state.velocities, k)));
  }
  return sum;
}

// Pulls the particles within `radius` of the sheet's middle out of its plane by `height`: a
// local spike of stretch, as an impact leaves it.
void pullMiddle(Sheet& sheet, double radius, double height) {
  const cloth::Vector3 middle(0.5, 0.0, 0.5);
  for (cloth::Index i = 0; i < sheet.asset->particleCount(); ++i) {
    auto x = cloth::particle(sheet.state.positions, i);
    const double distance = (cloth::Vector3(x) - middle).norm();
    if (distance < radius) x.y() += height * (1.0 - distance / radius);
  }
}

cloth::StrainLimitResult limit(Sheet& sheet, const std::vector<cloth::ParticleConstraint>& pins = {},
                               std::size_t firstContact = 0) {
  cloth::StrainLimiter limiter;
  return limiter.apply(*sheet.asset, sheet.masses, pins, firstContact == 0 ? pins.size() : firstContact,
                       nullptr, kBounds, {}, 1.0, 1.0, kStep, sheet.state);
}

}  // namespace

TEST_CASE("a sheet pulled into a 30% stretch comes back to the bound", "[strain limit]") {
  Sheet sheet = makeSheet(16);
  // A cone 0.2 m high over a 0.25 m radius stretches the triangles around the middle by about
  // 30% (sqrt(1 + (0.2/0.25)^2) = 1.28) and leaves the rest of the sheet as it was.
  pullMiddle(sheet, 0.25, 0.2);
  const double before = largestStrain(sheet);
  CAPTURE(before);
  REQUIRE(before > 0.25);
  // A pin at a corner, far from the pulled middle, so that the sheet is not free (a free one also
  // gets its angular momentum restored, tested below) and v changes by exactly dx / h.
  std::vector<cloth::ParticleConstraint> pin(1);
  pin[0].anchor = cloth::particle(sheet.state.positions, 0);
  const cloth::StrainLimitResult result = limit(sheet, pin);
  CAPTURE(result.sweeps, result.strainBefore, result.strainAfter, result.reverted);
  CHECK_FALSE(result.reverted);
  CHECK(result.strainBefore == Approx(before));
  CHECK(largestStrain(sheet) <= 0.10 + 1e-6);
  CHECK(result.strainAfter == Approx(largestStrain(sheet)));
  // The velocities took the displacement over the step: x1 = x0 + h v1 still holds.
  Sheet untouched = makeSheet(16);
  pullMiddle(untouched, 0.25, 0.2);
  const cloth::Vector moved = sheet.state.positions - untouched.state.positions;
  CHECK((sheet.state.velocities - moved / kStep).norm() < 1e-9 * (1.0 + moved.norm() / kStep));
  CHECK(moved.norm() > 0.01);
}

TEST_CASE("a compressed triangle is opened back to the compression bound", "[strain limit]") {
  Sheet sheet = makeSheet(8);
  // Squash the sheet to 70% along x: every wu is 0.7.
  for (cloth::Index i = 0; i < sheet.asset->particleCount(); ++i)
    sheet.state.positions[3 * i] *= 0.7;
  REQUIRE(largestStrain(sheet) == Approx(0.3));
  const cloth::StrainLimitResult result = limit(sheet);
  CAPTURE(result.sweeps, result.strainAfter);
  CHECK_FALSE(result.reverted);
  CHECK(largestStrain(sheet) <= 0.10 + 1e-6);
}

TEST_CASE("strain limiting a free spinning sheet keeps its linear and angular momentum",
          "[strain limit]") {
  Sheet sheet = makeSheet(12);
  std::mt19937 generator(7);
  std::uniform_real_distribution<double> noise(-0.05, 0.05);
  // Spinning about a tilted axis through (0.3, 0, 0.2), drifting, with random velocities on top.
  const cloth::Vector3 omega(1.0, 6.0, -2.0), drift(0.4, -1.0, 0.3), pivot(0.3, 0.0, 0.2);
  for (cloth::Index i = 0; i < sheet.asset->particleCount(); ++i) {
    const cloth::Vector3 x = cloth::particle(sheet.state.positions, i);
    cloth::particle(sheet.state.velocities, i) =
        drift + omega.cross(x - pivot) + cloth::Vector3(noise(generator), noise(generator), noise(generator));
  }
  pullMiddle(sheet, 0.3, 0.2);
  const cloth::Vector3 linear = linearMomentum(sheet), angular = angularMomentum(sheet);
  const cloth::StrainLimitResult result = limit(sheet);
  CAPTURE(result.sweeps, result.strainBefore, result.strainAfter, result.largestMove);
  REQUIRE(result.largestMove > 0.01);  // it did move the sheet
  CHECK_FALSE(result.reverted);
  CHECK((linearMomentum(sheet) - linear).norm() <= 1e-12 * linear.norm());
  CHECK((angularMomentum(sheet) - angular).norm() <= 1e-12 * angular.norm());
}

TEST_CASE("strain limiting never moves a pin, and moves a contact only over its surface",
          "[strain limit]") {
  Sheet sheet = makeSheet(16);
  pullMiddle(sheet, 0.25, 0.2);
  // Two pins (the user's), then two contacts the contact stage would add: one sliding (a plane
  // constraint), one sticking (a pin), both on a surface of normal n through the particle.
  const cloth::Vector3 normal = cloth::Vector3(0.3, 1.0, -0.2).normalized();
  std::vector<cloth::ParticleConstraint> constraints;
  const auto add = [&](cloth::Index p, cloth::ConstraintKind kind) {
    cloth::ParticleConstraint constraint;
    constraint.particle = p;
    constraint.kind = kind;
    constraint.axis = normal;
    constraint.anchor = cloth::particle(sheet.state.positions, p);
    constraints.push_back(constraint);
  };
  // Particles on the slope of the pulled middle, so the limiter has to move them, and none next
  // to another (two pins one edge apart on the slope would hold a stretched edge no correction
  // can shorten).
  const cloth::Index middle = 8 * 16 + 8;
  add(middle - 3, cloth::ConstraintKind::Pin);
  add(middle + 3, cloth::ConstraintKind::Pin);
  add(middle + 2 * 16, cloth::ConstraintKind::Plane);
  add(middle - 2 * 16, cloth::ConstraintKind::Pin);
  const cloth::Vector start = sheet.state.positions;
  const cloth::StrainLimitResult result = limit(sheet, constraints, 2);
  CAPTURE(result.sweeps, result.strainAfter);
  CHECK_FALSE(result.reverted);
  CHECK(largestStrain(sheet) <= 0.10 + 1e-6);
  for (int k = 0; k < 4; ++k) {
    const cloth::Index p = constraints[k].particle;
    const cloth::Vector3 move = cloth::particle(sheet.state.positions, p) - cloth::particle(start, p);
    CAPTURE(k, move.transpose());
    if (k < 2) {
      CHECK(move.norm() == 0.0);  // the user's pins hold exactly
    } else {
      CHECK(std::abs(move.dot(normal)) < 1e-14);  // contacts slide, never into the obstacle
      CHECK(move.norm() > 1e-4);                  // and do slide
    }
  }
}

TEST_CASE("a cloth far outside its bounds everywhere is left to the stepper", "[strain limit]") {
  // Pinned at two corners and pulled to 160% along z: the sweeps cannot bring it back (each
  // correction reaches a few triangles), so the limiter leaves the candidate as it was.
  Sheet sheet = makeSheet(16);
  for (cloth::Index i = 0; i < sheet.asset->particleCount(); ++i)
    sheet.state.positions[3 * i + 2] *= 1.6;
  std::vector<cloth::ParticleConstraint> pins(2);
  pins[0].particle = 0;
  pins[1].particle = 15;
  for (cloth::ParticleConstraint& pin : pins) pin.anchor = cloth::particle(sheet.state.positions, pin.particle);
  const cloth::Vector start = sheet.state.positions, startVelocity = sheet.state.velocities;
  const cloth::StrainLimitResult result = limit(sheet, pins);
  CHECK(result.reverted);
  CHECK(sheet.state.positions == start);
  CHECK(sheet.state.velocities == startVelocity);
}

TEST_CASE("the stepper limits the strain of a sheet a fast box strikes, and contact holds",
          "[strain limit][contact]") {
  // The sweep scene's box crosses the hanging sheet at 5 m/s: the triangles it drags are the ones
  // the limiter takes back to the bound, while no particle ends inside the box. Bounds of 5%,
  // well under what the drag does (10.3% before the limiter was measured with the default 10%,
  // too near it to tell a limiter at work from one that is not).
  samples::SceneOptions options;
  options.cloth.material.maxStretch = 0.05;
  options.cloth.material.maxCompression = 0.05;
  engine::Scene scene = samples::findBuiltInScene("sweep")->build(options);
  const engine::RunStatistics run = testing::runFrames(scene, 60);
  CAPTURE(run.strainLimitedSteps, run.peakStrainBeforeLimit, run.peakStrain, run.maxPenetrations);
  CHECK(run.strainLimitedSteps > 0);
  CHECK(run.peakStrainBeforeLimit > 0.06);
  CHECK(run.failedFrames == 0);
  CHECK(run.maxPenetrations == 0);
  CHECK(run.peakStrain <= 0.05 + 1e-6);
}
