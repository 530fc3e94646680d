// Air drag and lift (cloth/include/largesteps/cloth/aerodynamics.h): the drag's velocity
// Jacobian against finite differences, the plate forces against their closed forms, the wind
// field's determinism, smoothness and mean, the terminal velocity of a falling sheet, one step
// of each integrator against its closed form, and a light flag in a gusty 15 m/s wind at one
// step per 30 Hz frame.

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>

#include "finite_difference.h"
#include "largesteps/cloth/aerodynamics.h"
#include "largesteps/cloth/cloth.h"
#include "largesteps/cloth/triangle_mesh.h"

using namespace largesteps;
using cloth::Index;
using cloth::Vector;
using cloth::Vector3;

namespace {

// A columns x rows grid of particles spanning width (along uAxis) by height (along vAxis) from
// `origin`, with alternating diagonals like makeGridSheet; particle (i, j) is j * columns + i.
cloth::TriangleMesh makeRectangle(int columns, int rows, double width, double height,
                                  const Vector3& origin, const Vector3& uAxis,
                                  const Vector3& vAxis) {
  cloth::TriangleMesh mesh;
  const double du = width / (columns - 1), dv = height / (rows - 1);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i)
      mesh.positions.push_back(origin + (i * du) * uAxis + (j * dv) * vAxis);
  const auto index = [&](int i, int j) { return static_cast<Index>(j * columns + i); };
  const auto rest = [&](Index p) { return cloth::Vector2((p % columns) * du, (p / columns) * dv); };
  for (int j = 0; j + 1 < rows; ++j) {
    for (int i = 0; i + 1 < columns; ++i) {
      const Index a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1),
                  d = index(i, j + 1);
      const std::array<std::array<Index, 3>, 2> pair =
          (i + j) % 2 == 0 ? std::array<std::array<Index, 3>, 2>{{{a, b, c}, {a, c, d}}}
                           : std::array<std::array<Index, 3>, 2>{{{a, b, d}, {b, c, d}}};
      for (const auto& triangle : pair) {
        mesh.triangles.push_back(triangle);
        mesh.restCoordinates.push_back({rest(triangle[0]), rest(triangle[1]), rest(triangle[2])});
      }
    }
  }
  return mesh;
}

double totalMass(const cloth::Cloth& sheet) {
  double mass = 0.0;
  for (double m : sheet.masses())
    mass += m;
  return mass;
}

Vector3 centreOfMass(const cloth::Cloth& sheet) {
  Vector3 sum = Vector3::Zero();
  for (Index i = 0; i < sheet.asset().particleCount(); ++i)
    sum += sheet.masses()[i] * cloth::particle(sheet.state().positions, i);
  return sum / totalMass(sheet);
}

Vector3 meanVelocity(const cloth::Cloth& sheet) {
  Vector3 sum = Vector3::Zero();
  for (Index i = 0; i < sheet.asset().particleCount(); ++i)
    sum += sheet.masses()[i] * cloth::particle(sheet.state().velocities, i);
  return sum / totalMass(sheet);
}

cloth::AirSettings gustyAir() {
  cloth::AirSettings air;
  air.enabled = true;
  air.windVelocity = Vector3(8.0, 1.0, -5.0);
  air.gustStrength = 0.5;
  air.turbulence = 0.2;
  air.seed = 3;
  return air;
}

}  // namespace

TEST_CASE("air: the drag's velocity Jacobian matches finite differences of the force", "[air]") {
  auto asset = cloth::ClothAsset::fromMesh(
      cloth::makeGridSheet(4, 1.0, 1.0, Vector3::Zero(), Vector3(0.0, 1.0, 0.0)));
  const Index n = asset->particleCount();
  std::mt19937 generator(11);
  Vector positions(3 * n);
  for (Index i = 0; i < n; ++i)
    cloth::particle(positions, i) =
        asset->restPositions()[i] + 0.1 * testing::randomUnitVector(generator);
  const Vector velocities = testing::uniformVector(generator, 3 * n, -3.0, 3.0);
  cloth::AirSettings air = gustyAir();
  air.liftCoefficient = 0.0;  // lift is explicit: A holds the drag's Jacobian only
  const double time = 0.37;

  const auto force = [&](const Eigen::VectorXd& v) {
    Vector f = Vector::Zero(3 * n);
    cloth::addAirTerms(*asset, air, positions, v, time, cloth::SystemCoefficients::forcesOnly(),
                       nullptr, f);
    return f;
  };
  // D = -df/dv alone: massScale, stiffnessScale and correctionScale zero, dampingScale one.
  cloth::BlockSparseMatrix matrix(asset->pattern());
  matrix.setZero();
  Vector unused = Vector::Zero(3 * n);
  cloth::addAirTerms(*asset, air, positions, velocities, time, {0.0, 1.0, 0.0, 1.0, 0.0}, &matrix,
                     unused);
  const Eigen::MatrixXd damping = matrix.toDense();
  CHECK(unused.isApprox(force(velocities)));  // the same force with or without the matrix
  CHECK_JACOBIAN_CLOSE(testing::compareJacobian(force, velocities, -damping), 1e-7);
  // Symmetric positive semidefinite: A = M + h D stays so.
  CHECK((damping - damping.transpose()).cwiseAbs().maxCoeff() <= 1e-14 * damping.norm());
  CHECK(testing::smallestEigenvalueRatio(damping) >= -1e-12);

  // Per triangle: dragDamping = -d drag / d vbar, i.e. d drag / d (relative wind).
  const Vector3 x0(0.1, -0.2, 0.05), x1(0.9, 0.1, -0.1), x2(0.2, 0.7, 0.3);
  const Eigen::VectorXd relative = Vector3(2.0, -1.0, 4.0);
  const auto drag = [&](const Eigen::VectorXd& r) {
    return Eigen::VectorXd(cloth::triangleAirForce(air, x0, x1, x2, r).drag);
  };
  const cloth::TriangleAirForce triangle = cloth::triangleAirForce(air, x0, x1, x2, relative);
  CHECK_JACOBIAN_CLOSE(testing::compareJacobian(drag, relative, triangle.dragDamping), 1e-8);
}

TEST_CASE("air: a plate edge-on feels nothing, face-on the plate's drag, at 45 degrees its lift",
          "[air]") {
  cloth::AirSettings air;
  air.enabled = true;
  const Vector3 x0(0.0, 0.0, 0.0), x1(2.0, 0.0, 0.0), x2(0.0, 1.5, 0.0);  // normal +z, A 1.5
  const double area = 1.5;

  // Moving edge-on through still air, in any direction within its plane.
  for (const Vector3& velocity : {Vector3(3.0, 0.0, 0.0), Vector3(-2.0, 5.0, 0.0)}) {
    const cloth::TriangleAirForce moving = cloth::triangleAirForce(air, x0, x1, x2, -velocity);
    CHECK(moving.drag.norm() == 0.0);
    CHECK(moving.lift.norm() == 0.0);
    CHECK(moving.dragDamping.norm() == 0.0);
  }

  // Facing a wind of U along either side of its normal: 1/2 rho C_d A U^2 along the wind, no lift.
  const double speed = 12.0;
  const double expected = 0.5 * air.density * air.dragCoefficient * area * speed * speed;
  for (double side : {1.0, -1.0}) {
    const Vector3 wind(0.0, 0.0, side * speed);
    const cloth::TriangleAirForce facing = cloth::triangleAirForce(air, x0, x1, x2, wind);
    CHECK((facing.drag - expected * wind / speed).norm() <= 1e-12 * expected);
    CHECK(facing.lift.norm() <= 1e-12 * expected);
  }

  // At 45 degrees: lift of size 1/2 rho C_l A U^2 sin cos, perpendicular to the wind, on the side
  // the pressure pushes (+z here); drag 1/2 rho C_d A (U sin)^2 along the normal.
  const Vector3 wind = speed * Vector3(1.0, 0.0, 1.0).normalized();
  const cloth::TriangleAirForce inclined = cloth::triangleAirForce(air, x0, x1, x2, wind);
  const double dynamicForce = 0.5 * air.density * area * speed * speed;
  CHECK(inclined.lift.norm() == Approx(dynamicForce * air.liftCoefficient * 0.5).epsilon(1e-12));
  CHECK(std::abs(inclined.lift.dot(wind)) <= 1e-12 * dynamicForce * speed);
  CHECK(inclined.lift.z() > 0.0);
  CHECK(inclined.drag.z() == Approx(dynamicForce * air.dragCoefficient * 0.5).epsilon(1e-12));
  CHECK(inclined.drag.head<2>().norm() <= 1e-12 * dynamicForce);

  // A degenerate triangle feels nothing rather than a non-finite force.
  const cloth::TriangleAirForce flat = cloth::triangleAirForce(air, x0, x1, 2.0 * x1, wind);
  CHECK(flat.drag.norm() == 0.0);
  CHECK(flat.lift.norm() == 0.0);
}

TEST_CASE("air: the wind field is deterministic, smooth, and averages to the mean wind", "[air]") {
  const cloth::AirSettings air = gustyAir();
  const double speed = air.windVelocity.norm();
  const Vector3 point(0.3, 1.7, -0.4);

  // Deterministic: the same call gives the same bits; another seed another field.
  const Vector3 first = cloth::windAt(air, point, 2.5);
  CHECK((cloth::windAt(air, point, 2.5) - first).norm() == 0.0);
  cloth::AirSettings reseeded = air;
  reseeded.seed = 4;
  CHECK((cloth::windAt(reseeded, point, 2.5) - first).norm() > 1e-3 * speed);

  // Smooth: a small step changes the wind little, and the central differences at two steps agree
  // (the field is differentiable, no jumps or kinks there).
  const double step = 1e-5;
  for (const Vector3& axis :
       {Vector3::UnitX().eval(), Vector3::UnitY().eval(), Vector3::UnitZ().eval()}) {
    CHECK((cloth::windAt(air, point + step * axis, 2.5) - first).norm() < 1e-3 * speed);
    const auto slope = [&](double h) {
      return ((cloth::windAt(air, point + h * axis, 2.5) -
               cloth::windAt(air, point - h * axis, 2.5)) /
              (2.0 * h))
          .eval();
    };
    CHECK((slope(1e-3) - slope(1e-4)).norm() <= 1e-3 * (slope(1e-4).norm() + speed));
  }
  CHECK((cloth::windAt(air, point, 2.5 + step) - first).norm() < 1e-3 * speed);

  // The time average at a fixed point over 2000 s approaches the mean wind, while the wind itself
  // varies by a good fraction of its speed.
  const Vector3 direction = air.windVelocity / speed;
  Vector3 sum = Vector3::Zero();
  double sumSquares = 0.0;
  const int samples = 200000;
  for (int k = 0; k < samples; ++k) {
    const Vector3 wind = cloth::windAt(air, point, 0.01 * k);
    sum += wind;
    sumSquares += (wind - air.windVelocity).squaredNorm();
  }
  const Vector3 mean = sum / samples;
  const double deviation = std::sqrt(sumSquares / samples);
  CAPTURE(mean.transpose(), deviation);
  CHECK((mean - air.windVelocity).norm() < 0.01 * speed);
  CHECK(deviation > 0.1 * speed);

  // Gusts stronger than the wind stop it but never reverse it; no wind, no gusts.
  cloth::AirSettings violent = air;
  violent.gustStrength = 1.5;
  violent.turbulence = 0.0;
  double slowest = speed;
  for (int k = 0; k < 20000; ++k)
    slowest = std::min(slowest, cloth::windAt(violent, point, 0.01 * k).dot(direction));
  CHECK(slowest == 0.0);
  cloth::AirSettings still = air;
  still.windVelocity.setZero();
  CHECK(cloth::windAt(still, point, 2.5).norm() == 0.0);
}

TEST_CASE("air: a sheet falling flat reaches the terminal velocity m g = 1/2 rho C_d A v^2",
          "[air]") {
  const auto asset = cloth::ClothAsset::fromMesh(cloth::makeGridSheet(
      12, 1.0, 1.0, Vector3(-0.5, 100.0, -0.5), Vector3(0.0, 0.0, 1.0)));  // horizontal, 1 m^2
  // A flat plate falling face-down is neutral to tilting in this model (the pressure's centre is
  // the centroid), so the solver's error would slowly tip it into a glide: solve tightly.
  cloth::ClothSettings withAir;
  withAir.solver.tolerance = 1e-10;
  withAir.air.enabled = true;
  cloth::Cloth falling(asset, withAir);
  cloth::Cloth free(asset, cloth::ClothSettings{});
  for (int frame = 0; frame < 90; ++frame) {  // 3 s; the time constant v / g is 0.13 s
    REQUIRE_FALSE(falling.advance(1.0 / 30.0).failed);
    REQUIRE_FALSE(free.advance(1.0 / 30.0).failed);
  }
  const double mass = totalMass(falling);  // kg, from the cloth's own masses
  const double gravity = -withAir.gravity.y();
  const double terminal =
      std::sqrt(2.0 * mass * gravity / (withAir.air.density * withAir.air.dragCoefficient * 1.0));
  const Vector3 velocity = meanVelocity(falling);
  CAPTURE(mass, terminal, velocity.transpose(), falling.maxStrain());
  // Backward Euler's steady state is exactly f(v) = 0, so only the solve's error remains.
  CHECK(-velocity.y() == Approx(terminal).epsilon(1e-6));
  CHECK(std::hypot(velocity.x(), velocity.z()) < 1e-6 * terminal);   // straight down
  CHECK(centreOfMass(falling).y() > centreOfMass(free).y() + 30.0);  // free fall drops 44 m
}

TEST_CASE("air: one step of either integrator from rest in a face-on wind matches its formula",
          "[air]") {
  // A sheet at rest facing a uniform wind U: every particle feels 1/2 rho C_d U^2 per unit
  // area, so the internal forces stay zero and each integrator's dv has a closed form.
  const auto asset = cloth::ClothAsset::fromMesh(
      cloth::makeGridSheet(8, 1.0, 1.0, Vector3::Zero(), Vector3(0.0, 1.0, 0.0)));  // normal z
  const double h = 1.0 / 30.0, speed = 15.0;
  for (const auto kind :
       {cloth::IntegratorKind::ImplicitEuler, cloth::IntegratorKind::SymplecticEuler}) {
    cloth::ClothSettings settings;
    settings.integrator = kind;
    settings.gravity.setZero();
    settings.stepper.adaptive = false;
    settings.solver.tolerance = 1e-12;
    settings.air.enabled = true;
    settings.air.windVelocity = Vector3(0.0, 0.0, speed);
    cloth::Cloth sheet(asset, settings);
    REQUIRE_FALSE(sheet.advance(h).failed);
    const cloth::AirSettings& air = settings.air;
    const double density = settings.material.density;                                 // kg/m^2
    const double pressure = 0.5 * air.density * air.dragCoefficient * speed * speed;  // N/m^2
    // Implicit: (density + h rho C_d U) dv = h pressure, the drag linearised about v0 = 0.
    const double expected =
        kind == cloth::IntegratorKind::ImplicitEuler
            ? h * pressure / (density + h * air.density * air.dragCoefficient * speed)
            : h * pressure / density;
    CAPTURE(static_cast<int>(kind), expected);
    for (Index i = 0; i < asset->particleCount(); ++i) {
      const Vector3 v = cloth::particle(sheet.state().velocities, i);
      REQUIRE((v - Vector3(0.0, 0.0, expected)).norm() <= 1e-8 * expected);
    }
  }

  // Air switched off leaves a step exactly as it was, whatever the other air settings say.
  cloth::ClothSettings off;
  off.air.windVelocity = Vector3(0.0, 0.0, speed);
  off.air.gustStrength = 0.5;
  cloth::Cloth windless(asset, off), plain(asset, cloth::ClothSettings{});
  windless.advance(h);
  plain.advance(h);
  CHECK((windless.state().positions - plain.state().positions).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("air: a light flag in a gusty 15 m/s wind stays finite and streams downwind at 30 fps",
          "[air][stability]") {
  // A 1 m x 0.6 m flag (24 x 16 particles, 0.1 kg/m^2) on a vertical pole at x = z = 0, held
  // along its whole pole edge, starting square to the wind (along +z) so that it must swing
  // round through 90 degrees.
  const double length = 1.0, height = 0.6;
  const auto asset = cloth::ClothAsset::fromMesh(makeRectangle(
      24, 16, length, height, Vector3(0.0, 1.4, 0.0), Vector3::UnitZ(), Vector3::UnitY()));
  cloth::ClothSettings settings;
  settings.air.enabled = true;
  settings.air.windVelocity = Vector3(15.0, 0.0, 0.0);
  settings.air.gustStrength = 0.3;
  settings.air.turbulence = 0.1;
  settings.air.seed = 1;
  cloth::Cloth flag(asset, settings);
  for (Index j = 0; j < 16; ++j)
    flag.pin(j * 24);

  double peakStrain = 0.0, meanDownwind = 0.0;
  int steps = 0, rejected = 0;
  const int frames = 150;  // 5 s at 30 fps
  for (int frame = 0; frame < frames; ++frame) {
    const cloth::FrameProfile profile = flag.advance(1.0 / 30.0);
    REQUIRE_FALSE(profile.failed);
    REQUIRE(flag.state().positions.allFinite());
    REQUIRE(flag.state().velocities.allFinite());
    peakStrain = std::max(peakStrain, flag.maxStrain());
    steps += profile.steps;
    rejected += profile.rejected;
    if (frame >= frames - 30)
      meanDownwind += centreOfMass(flag).x() / 30.0;  // the last second
  }
  const Vector3 centre = centreOfMass(flag);
  CAPTURE(peakStrain, steps, rejected, meanDownwind, centre.transpose());
  // Measured: 0.107 here (about 7 steps a frame), 0.02 at steps of 1 ms. The force's dependence
  // on the triangles' normals is explicit, and at large steps the flapping rear of the flag
  // overshoots in stretch along the wind (aerodynamics.h); bounded, it does not grow over 20 s.
  CHECK(peakStrain < 0.15);
  CHECK(meanDownwind > length / 3.0);
  CHECK(centre.x() > length / 3.0);
}
