// Invariants of the per-element terms, stretch, shear and bend alike (../shared/docs/method.md
// section 7): no force at rest or under rigid motion, zero net force and torque. Helpers shared
// with the other element tests: element_test_support.h.

#include <algorithm>
#include <utility>

#include "element_test_support.h"
#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"

using namespace largesteps::cloth;
using largesteps::testing::cornerForce;
using largesteps::testing::deformedCorners;
using largesteps::testing::foldedStencil;
using largesteps::testing::kBend;
using largesteps::testing::kEnergyScale;
using largesteps::testing::kStrainCases;
using largesteps::testing::MembraneTerm;
using largesteps::testing::membraneTerms;
using largesteps::testing::randomRotation;
using largesteps::testing::randomShape;
using largesteps::testing::randomStencil;
using largesteps::testing::randomTriangle;
using largesteps::testing::rigidlyMoved;
using largesteps::testing::Stencil;
using largesteps::testing::StencilShape;
using largesteps::testing::StrainCase;
using largesteps::testing::Triangle;
using largesteps::testing::uniformVector;

namespace {

// Velocities of the rigid motion v = omega x r + c at the given points.
Vector rigidVelocities(const Vector& positions, const Vector3& spin, const Vector3& drift) {
  Vector velocities(positions.size());
  for (Eigen::Index k = 0; k < positions.size() / 3; ++k) {
    velocities.segment<3>(3 * k) = spin.cross(Vector3(positions.segment<3>(3 * k))) + drift;
  }
  return velocities;
}

// Net force and net torque about the origin of a set of corner forces, relative to the largest
// corner force (times the largest lever arm for the torque).
std::pair<double, double> netForceAndTorque(const Vector& positions, const Vector& forces) {
  Vector3 force = Vector3::Zero(), torque = Vector3::Zero();
  double largestForce = 0.0, largestArm = 0.0;
  for (Eigen::Index k = 0; k < positions.size() / 3; ++k) {
    force += forces.segment<3>(3 * k);
    torque += positions.segment<3>(3 * k).cross(forces.segment<3>(3 * k));
    largestForce = std::max(largestForce, forces.segment<3>(3 * k).norm());
    largestArm = std::max(largestArm, positions.segment<3>(3 * k).norm());
  }
  return {force.norm() / largestForce, torque.norm() / (largestForce * largestArm)};
}

}  // namespace

TEST_CASE("no element force at rest or under rigid motion", "[energy][invariants]") {
  std::mt19937 generator(31);
  const StretchEnergy stretch{5000.0, 250.0};
  const ShearEnergy shear{500.0, 25.0};
  for (int trial = 0; trial < 5; ++trial) {
    INFO("trial " << trial);
    const Triangle triangle = randomTriangle(generator);
    const double area = triangle.constants.restArea;
    auto force = [&](const Vector& x, const Vector& v) {
      const TriangleDeformation deformation = triangleDeformation(triangle.constants, x, v);
      MembraneResponse response = stretch.evaluate(deformation, area, HessianMode::Exact);
      response += shear.evaluate(deformation, area, HessianMode::Exact);
      return cornerForce(triangle, response);
    };
    // Force scale: a 1% strain of this triangle, k a |dw|.
    const double scale = 0.01 * stretch.stiffness * area * triangle.map.cwiseAbs().maxCoeff();
    const Vector rest = deformedCorners(triangle, {"rest", 1.0, 1.0, 0.0}, 0.0, generator);
    const Vector3 spin = uniformVector(generator, 3, -2.0, 2.0);
    const Vector3 drift = uniformVector(generator, 3, -2.0, 2.0);
    CHECK(force(rest, Vector::Zero(9)).norm() < 1e-9 * scale);
    CHECK(force(rest, rigidVelocities(rest, spin, drift)).norm() < 1e-9 * scale);
    // A deformed triangle moving rigidly: Cdot = 0, so only the elastic force remains.
    const Vector deformed = deformedCorners(triangle, kStrainCases[2], 0.01, generator);
    const Vector elasticOnly = force(deformed, Vector::Zero(9));
    CHECK(elasticOnly.norm() > scale);
    CHECK((force(deformed, rigidVelocities(deformed, spin, drift)) - elasticOnly).norm() <
          1e-9 * elasticOnly.norm());

    const StencilShape shape = randomShape(generator);
    const Vector12 flat = rigidlyMoved(foldedStencil(shape, 0.0, 0.0), randomRotation(generator),
                                       uniformVector(generator, 3, -1.0, 1.0));
    const Vector12 folded = rigidlyMoved(foldedStencil(shape, 0.4, -0.9), randomRotation(generator),
                                         uniformVector(generator, 3, -1.0, 1.0));
    const double bendScale = 0.01 * kBend.stiffness * kEnergyScale;  // 0.01 rad of bend per metre
    CHECK(kBend.evaluate(flat, rigidVelocities(flat, spin, drift), kEnergyScale, 0.0).force.norm() <
          1e-9 * bendScale);
    const Vector12 bendElastic = kBend.evaluate(folded, Vector12::Zero(), kEnergyScale, 0.0).force;
    const Vector12 bendMoving =
        kBend.evaluate(folded, rigidVelocities(folded, spin, drift), kEnergyScale, 0.0).force;
    CHECK(bendElastic.norm() > bendScale);
    CHECK((bendMoving - bendElastic).norm() < 1e-9 * bendElastic.norm());
  }
}

TEST_CASE("element forces have zero sum and zero torque", "[energy][invariants]") {
  std::mt19937 generator(32);
  for (const MembraneTerm& term : membraneTerms(0.05)) {
    for (const StrainCase& strain : kStrainCases) {
      const Triangle triangle = randomTriangle(generator);
      const Vector positions = deformedCorners(triangle, strain, 0.02, generator);
      const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
      const Vector forces = cornerForce(
          triangle, term.evaluate(triangleDeformation(triangle.constants, positions, velocities),
                                  triangle.constants.restArea, HessianMode::Exact));
      const auto [netForce, netTorque] = netForceAndTorque(positions, forces);
      INFO(term.name << ", " << strain.name);
      CHECK(netForce < 1e-12);
      CHECK(netTorque < 1e-12);
    }
  }
  for (int trial = 0; trial < 5; ++trial) {
    const Stencil stencil = randomStencil(generator);
    const Vector12 velocities = uniformVector(generator, 12, -1.0, 1.0);
    const Vector forces = kBend.evaluate(stencil.positions, velocities, kEnergyScale, 0.3).force;
    const auto [netForce, netTorque] = netForceAndTorque(stencil.positions, forces);
    INFO("bend trial " << trial);
    CHECK(netForce < 1e-12);
    CHECK(netTorque < 1e-12);
  }
}
