// Per-element checks of the bend term (../shared/docs/method.md section 7): the bend angle and its
// gradient, the force against finite differences of the energy, the damping Jacobian, the
// Gauss-Newton stiffness against finite differences of the force, the solver's kernel against
// BendEnergy::evaluate, and the angle against atan2 of exact sine and cosine terms. Stencil helpers (layout in
// cloth_asset.h: edge x0-x1, wing tips x2 and x3) are in element_test_support.h.

#include <cmath>

#include "element_test_support.h"
#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"

using namespace largesteps::cloth;
using largesteps::testing::compareGradient;
using largesteps::testing::compareJacobian;
using largesteps::testing::foldedStencil;
using largesteps::testing::kBend;
using largesteps::testing::kEnergyScale;
using largesteps::testing::randomRotation;
using largesteps::testing::randomShape;
using largesteps::testing::randomStencil;
using largesteps::testing::rigidlyMoved;
using largesteps::testing::smallestEigenvalueRatio;
using largesteps::testing::Stencil;
using largesteps::testing::StencilShape;
using largesteps::testing::uniform;
using largesteps::testing::uniformVector;

TEST_CASE(
    "bend angle: zero when flat, the fold when folded, invariant under rigid motion and "
    "relabelling",
    "[energy][bend]") {
  std::mt19937 generator(21);
  for (int trial = 0; trial < 8; ++trial) {
    const StencilShape shape = randomShape(generator);
    const Matrix3 rotation = randomRotation(generator);
    const Vector3 offset = uniformVector(generator, 3, -2.0, 2.0);
    const double fold = uniform(generator, -2.5, 2.5);
    INFO("trial " << trial << ", fold " << fold);
    CHECK(std::abs(bendAngle(foldedStencil(shape, 0.0, 0.0))) < 1e-14);
    CHECK(std::abs(bendAngle(rigidlyMoved(foldedStencil(shape, 0.0, 0.0), rotation, offset))) <
          1e-12);
    // The same fold made by turning either wing gives the same signed angle.
    const Vector12 movedB = foldedStencil(shape, 0.0, fold);
    const Vector12 movedA = foldedStencil(shape, -fold, 0.0);
    CHECK(bendAngle(movedB) == Approx(fold).margin(1e-12));
    CHECK(bendAngle(movedA) == Approx(fold).margin(1e-12));
    // Mirror-symmetric folds (both wings lifted by half) are a rigid motion of the above.
    CHECK(bendAngle(foldedStencil(shape, -0.5 * fold, 0.5 * fold)) == Approx(fold).margin(1e-12));
    CHECK(bendAngle(rigidlyMoved(movedB, rotation, offset)) == Approx(fold).margin(1e-12));
    // The stencil described from the other triangle: x0 <-> x1 and x2 <-> x3.
    Vector12 relabelled;
    relabelled << movedB.segment<3>(3), movedB.segment<3>(0), movedB.segment<3>(9),
        movedB.segment<3>(6);
    CHECK(bendAngle(relabelled) == Approx(fold).margin(1e-12));
  }
  // Sign convention: lifting wing A towards its normal (+z) gives a negative angle.
  CHECK(bendAngle(foldedStencil({1.0, 0.5, 0.5, 0.5, 0.5}, 0.3, 0.0)) == Approx(-0.3));
}

TEST_CASE("bend angle gradient matches finite differences of the angle", "[energy][bend]") {
  std::mt19937 generator(22);
  for (int trial = 0; trial < 10; ++trial) {
    const Stencil stencil = randomStencil(generator);
    const BendResponse response =
        kBend.evaluate(stencil.positions, Vector12::Zero(), kEnergyScale, 0.0);
    INFO("trial " << trial << ", angle " << stencil.angle);
    CHECK(response.angle == Approx(stencil.angle).margin(1e-12));
    auto angle = [](const Eigen::VectorXd& x) { return bendAngle(Vector12(x)); };
    CHECK_JACOBIAN_CLOSE(compareGradient(angle, stencil.positions, response.angleGradient), 1e-6);
  }
}

TEST_CASE("bend force is minus the energy gradient, damping Jacobian is -dampingScale g g^T",
          "[energy][bend]") {
  std::mt19937 generator(23);
  const BendEnergy undamped{kBend.stiffness, 0.0};
  for (const double restAngle : {0.0, 0.4}) {
    for (int trial = 0; trial < 8; ++trial) {
      const Stencil stencil = randomStencil(generator);
      const Vector12 velocities = uniformVector(generator, 12, -1.0, 1.0);
      INFO("trial " << trial << ", angle " << stencil.angle << ", rest angle " << restAngle);
      auto energy = [&](const Eigen::VectorXd& x) {
        return undamped.evaluate(Vector12(x), velocities, kEnergyScale, restAngle).energy;
      };
      const BendResponse response =
          undamped.evaluate(stencil.positions, velocities, kEnergyScale, restAngle);
      CHECK_JACOBIAN_CLOSE(compareGradient(energy, stencil.positions, -response.force), 1e-6);

      auto minusForceOfVelocity = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
        return -kBend.evaluate(stencil.positions, Vector12(v), kEnergyScale, restAngle).force;
      };
      const BendResponse damped =
          kBend.evaluate(stencil.positions, velocities, kEnergyScale, restAngle);
      const Matrix12 damping =
          damped.dampingScale * damped.angleGradient * damped.angleGradient.transpose();
      CHECK(damped.dampingScale > 0.0);
      CHECK_JACOBIAN_CLOSE(compareJacobian(minusForceOfVelocity, velocities, damping), 1e-6);
    }
  }
}

TEST_CASE("bend stiffness is Gauss-Newton: exact at the rest angle, not when folded",
          "[energy][bend]") {
  std::mt19937 generator(24);
  const BendEnergy undamped{kBend.stiffness, 0.0};
  auto minusForce = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return -undamped.evaluate(Vector12(x), Vector12::Zero(), kEnergyScale, 0.0).force;
  };
  auto gaussNewton = [&](const Vector12& x) -> Matrix12 {
    const BendResponse response = undamped.evaluate(x, Vector12::Zero(), kEnergyScale, 0.0);
    return response.stiffnessScale * response.angleGradient * response.angleGradient.transpose();
  };
  for (int trial = 0; trial < 6; ++trial) {
    const StencilShape shape = randomShape(generator);
    const Matrix3 rotation = randomRotation(generator);
    const Vector3 offset = uniformVector(generator, 3, -1.0, 1.0);
    INFO("trial " << trial);
    // At theta = theta0 the dropped term s k (theta - theta0) d2theta/dx2 vanishes.
    const Vector12 flat = rigidlyMoved(foldedStencil(shape, 0.0, 0.0), rotation, offset);
    CHECK_JACOBIAN_CLOSE(compareJacobian(minusForce, flat, gaussNewton(flat)), 1e-6);
    // Folded by 1.5 rad the exact Jacobian holds that term and differs visibly.
    const Vector12 folded = rigidlyMoved(foldedStencil(shape, -0.75, 0.75), rotation, offset);
    const largesteps::testing::JacobianComparison comparison =
        compareJacobian(minusForce, folded, gaussNewton(folded));
    INFO(comparison.describe());
    CHECK(comparison.relativeError > 0.05);
    // A rank-one matrix with a positive scale: positive semidefinite at any angle.
    CHECK(smallestEigenvalueRatio(gaussNewton(folded)) >= -1e-9);
  }
}

TEST_CASE("bend kernel contributions equal the reference bend response", "[energy][bend][kernel]") {
  std::mt19937 generator(25);
  const double restAngle = 0.4;
  std::vector<BendConstants> stencils;
  Vector positions(12 * 9), velocities(12 * 9), correction(12 * 9);
  for (Index e = 0; e < 9; ++e) {
    BendConstants stencil{};
    stencil.particles = {4 * e, 4 * e + 1, 4 * e + 2, 4 * e + 3};
    stencil.energyScale = uniform(generator, 0.5, 3.0);
    stencil.restAngle = restAngle;
    stencils.push_back(stencil);
    Vector12 corners = randomStencil(generator).positions;
    if (e == 8) corners.segment<3>(6) = corners.segment<3>(0);  // wing A collapsed onto x0
    positions.segment<12>(12 * e) = corners;
    velocities.segment<12>(12 * e) = uniformVector(generator, 12, -1.0, 1.0);
    correction.segment<12>(12 * e) = uniformVector(generator, 12, -0.05, 0.05);
  }
  const SystemCoefficients coefficients{1.0, 0.03, 0.002, 0.04, 0.05};
  std::vector<BendContribution> contributions(stencils.size());
  evaluateBendElements(kBend, stencils, 0, static_cast<Index>(stencils.size()), positions,
                       velocities, correction, coefficients, contributions);
  for (Index e = 0; e < 9; ++e) {
    INFO("stencil " << e);
    const BendResponse reference =
        kBend.evaluate(positions.segment<12>(12 * e), velocities.segment<12>(12 * e),
                       stencils[e].energyScale, restAngle);
    const BendContribution& contribution = contributions[e];
    Vector12 gradient;
    for (int corner = 0; corner < 4; ++corner)
      gradient.segment<3>(3 * corner) = contribution.angleGradient[corner];
    const double expectedRightHandSide =
        coefficients.forceScale * reference.forceMagnitude +
        coefficients.correctionScale * reference.stiffnessScale *
            reference.angleGradient.dot(correction.segment<12>(12 * e));
    const double expectedMatrixScale = coefficients.dampingScale * reference.dampingScale +
                                       coefficients.stiffnessScale * reference.stiffnessScale;
    CHECK(gradient == reference.angleGradient);
    CHECK(contribution.rightHandSide == Approx(expectedRightHandSide).epsilon(1e-13).margin(0.0));
    CHECK(contribution.matrixScale == Approx(expectedMatrixScale).epsilon(1e-14).margin(0.0));
    if (e == 8) {
      // A collapsed wing carries no bending.
      CHECK(gradient.isZero(0.0));
      CHECK(contribution.rightHandSide == 0.0);
      CHECK(contribution.matrixScale == 0.0);
    } else {
      CHECK(contribution.matrixScale > 0.0);
    }
  }
}

TEST_CASE("bend angle is atan2 of the stencil's sine and cosine terms to one unit in the last place",
          "[energy][bend]") {
  // Integer corners keep every cross and dot product exact, and an edge along x of integer length
  // keeps |e| exact, so atan2 of the exact terms (bend_energy.cpp) is the reference; nearly flat
  // stencils take the kernel's series, folded ones std::atan2 itself.
  std::mt19937 generator(26);
  std::uniform_int_distribution<int> coordinate(-40, 40), height(20, 60), lift(-6, 6);
  int seriesCases = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const bool folded = trial % 10 == 0;
    const double length = 30.0 + trial % 7;
    const Vector3 x0(0.0, 0.0, 0.0), x1(length, 0.0, 0.0);
    const Vector3 x2(coordinate(generator), height(generator),
                     folded ? 4 * lift(generator) * 10 : lift(generator));
    const Vector3 x3(coordinate(generator), -height(generator),
                     folded ? 4 * lift(generator) * 10 : lift(generator));
    Vector12 stencil;
    stencil << x0, x1, x2, x3;
    const Vector3 edge = x1 - x0, sideA = x2 - x0, sideB = x3 - x0;
    const Vector3 normalA = edge.cross(sideA), normalB = sideB.cross(edge);
    const double sine = -normalA.dot(sideB) * length, cosine = normalA.dot(normalB);
    if (normalA.squaredNorm() == 0.0 || normalB.squaredNorm() == 0.0) continue;
    const double expected = std::atan2(sine, cosine);
    const double angle = bendAngle(stencil);
    INFO("trial " << trial << ", expected " << expected << ", got " << angle);
    const double unit = std::nextafter(std::abs(expected), INFINITY) - std::abs(expected);
    CHECK(std::abs(angle - expected) <= unit);
    if (cosine > 0.0 && 8.0 * std::abs(sine) <= cosine) ++seriesCases;
  }
  CHECK(seriesCases > 1000);
}
