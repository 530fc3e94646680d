// The solver's fused membrane kernel (membrane_element.h) against the references it replaces:
// the stretch and shear terms one at a time (stretch_energy.h, shear_energy.h), the closed-form
// shear projection against a dense eigen-decomposition with its negative eigenvalues set to
// zero, and its exact stiffness against finite differences of its own forces. Helpers shared
// with the other element tests: element_test_support.h.

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "element_test_support.h"
#include "finite_difference.h"
#include "largesteps/cloth/membrane_element.h"

using namespace largesteps::cloth;
using largesteps::testing::compareJacobian;
using largesteps::testing::deformedCorners;
using largesteps::testing::kStrainCases;
using largesteps::testing::randomTriangle;
using largesteps::testing::randomUnitVector;
using largesteps::testing::relativeDifference;
using largesteps::testing::shearDroppedTerm;
using largesteps::testing::smallestEigenvalueRatio;
using largesteps::testing::StrainCase;
using largesteps::testing::stretchDroppedTerm;
using largesteps::testing::Triangle;
using largesteps::testing::uniform;
using largesteps::testing::uniformVector;

namespace {

// The element's whole 9x9 matrix, corner 0's blocks derived as the assembly derives them.
Matrix9 expandedMatrix(const TriangleContribution& contribution) {
  const CornerZeroBlocks zero = cornerZeroBlocks(contribution);
  Matrix9 matrix;
  matrix.block<3, 3>(0, 0) = zero.block00;
  matrix.block<3, 3>(0, 3) = zero.block10.transpose();
  matrix.block<3, 3>(0, 6) = zero.block20.transpose();
  matrix.block<3, 3>(3, 0) = zero.block10;
  matrix.block<3, 3>(3, 3) = contribution.block11;
  matrix.block<3, 3>(3, 6) = contribution.block12;
  matrix.block<3, 3>(6, 0) = zero.block20;
  matrix.block<3, 3>(6, 3) = contribution.block12.transpose();
  matrix.block<3, 3>(6, 6) = contribution.block22;
  return matrix;
}

Vector9 expandedRightHandSide(const TriangleContribution& contribution) {
  Vector9 rightHandSide;
  rightHandSide << -(contribution.rightHandSide[0] + contribution.rightHandSide[1]),
      contribution.rightHandSide[0], contribution.rightHandSide[1];
  return rightHandSide;
}

// PSD part by dense eigen-decomposition: negative eigenvalues set to zero.
Matrix6 densePositivePart(const Matrix6& symmetric) {
  const Eigen::SelfAdjointEigenSolver<Matrix6> eigen(symmetric);
  const Vector6 clamped = eigen.eigenvalues().cwiseMax(0.0);
  return eigen.eigenvectors() * clamped.asDiagonal() * eigen.eigenvectors().transpose();
}

TriangleContribution contributionAt(const StretchEnergy& stretch, const ShearEnergy& shear,
                                    HessianMode mode, const Triangle& triangle,
                                    const TriangleDeformation& deformation,
                                    const Vector6& correctionF,
                                    const SystemCoefficients& coefficients) {
  return membraneContribution(stretch, shear, mode, triangle.constants, deformation,
                              correctionF.head<3>(), correctionF.tail<3>(), coefficients);
}

// A shear deformation of F itself: wu, wv of the given lengths at the given angle, in a random
// orientation, with random rates.
TriangleDeformation shearedDeformation(std::mt19937& generator, double lengthU, double lengthV,
                                       double angle, double rateSize) {
  const Vector3 axis = randomUnitVector(generator);
  const Vector3 across = axis.cross(randomUnitVector(generator)).normalized();
  return {lengthU * axis, lengthV * (std::cos(angle) * axis + std::sin(angle) * across),
          uniformVector(generator, 3, -rateSize, rateSize),
          uniformVector(generator, 3, -rateSize, rateSize)};
}

}  // namespace

TEST_CASE("membrane kernel equals the reference stretch and shear terms",
          "[energy][membrane][kernel]") {
  for (const HessianMode mode : {HessianMode::Exact, HessianMode::PositiveSemidefinite}) {
    for (const double dampingRatio : {0.0, 0.05}) {
      const StretchEnergy stretch{5000.0, dampingRatio * 5000.0, 0.9, 1.1};
      const ShearEnergy shear{500.0, dampingRatio * 500.0};
      for (unsigned seed = 1; seed <= 4; ++seed) {
        for (const StrainCase& strain : kStrainCases) {
          std::mt19937 generator(300 + seed);
          const Triangle triangle = randomTriangle(generator);
          const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
          const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
          const Vector correction = uniformVector(generator, 9, -0.05, 0.05);
          const SystemCoefficients coefficients{
              0.0, uniform(generator, 0.01, 0.1), uniform(generator, 1e-4, 1e-2),
              uniform(generator, 0.01, 0.1), uniform(generator, 0.01, 0.1)};
          const TriangleDeformation deformation =
              triangleDeformation(triangle.constants, positions, velocities);
          const Vector6 correctionF = triangle.map * correction;
          const TriangleContribution contribution = contributionAt(
              stretch, shear, mode, triangle, deformation, correctionF, coefficients);

          const double area = triangle.constants.restArea;
          MembraneResponse reference = stretch.evaluate(deformation, area, mode);
          reference += shear.evaluate(deformation, area, mode);
          const Matrix9 expectedMatrix = triangle.map.transpose() *
                                         (coefficients.dampingScale * reference.damping +
                                          coefficients.stiffnessScale * reference.stiffness) *
                                         triangle.map;
          const Vector9 expectedRightHandSide =
              -triangle.map.transpose() *
              (coefficients.forceScale * (reference.elasticStress + reference.dampingStress) +
               coefficients.correctionScale * (reference.stiffness * correctionF));
          const Matrix9 matrix = expandedMatrix(contribution);
          INFO(strain.name << ", seed " << seed << ", damping ratio " << dampingRatio
                           << (mode == HessianMode::Exact ? ", exact" : ", projected"));
          CHECK(relativeDifference(matrix, expectedMatrix) < 1e-12);
          CHECK(relativeDifference(expandedRightHandSide(contribution), expectedRightHandSide) <
                1e-12);
          // Symmetric to the last bit, as assembled.
          CHECK(matrix == matrix.transpose());
        }
      }
    }
  }
}

TEST_CASE("closed-form shear projection is the dense positive semidefinite part",
          "[energy][membrane][kernel][projection]") {
  // Shear alone, K = G^T K_F G (coefficients {0, 0, 1, 0, 0}); G has full column rank, so the
  // corner matrices agree exactly when the F-space ones do.
  const StretchEnergy noStretch{0.0, 0.0};
  const ShearEnergy shear{500.0, 25.0};
  const SystemCoefficients stiffnessOnly{0.0, 0.0, 1.0, 0.0, 0.0};
  std::mt19937 generator(41);
  const Triangle triangle = randomTriangle(generator);
  std::vector<std::pair<std::string, TriangleDeformation>> cases;
  // Seeded random shears from slight to extreme, with rates from none to ones that change the
  // sign of sigma = k C + kd Cdot against C (B then has two positive eigenvalues).
  for (int trial = 0; trial < 40; ++trial) {
    // Kept away from a right angle, where C and so sigma vanish at rest.
    const double slant = uniform(generator, 0.05, 1.4);
    const double angle = (trial / 4) % 2 == 0 ? slant : std::numbers::pi - slant;
    const double rateSizes[] = {0.0, 0.1, 1.0, 10.0};
    const double rateSize = rateSizes[trial % 4];
    cases.emplace_back("random " + std::to_string(trial),
                       shearedDeformation(generator, uniform(generator, 0.5, 1.5),
                                          uniform(generator, 0.5, 1.5), angle, rateSize));
  }
  const Vector3 a = uniformVector(generator, 3, -1.0, 1.0);
  const Vector3 b = a.cross(Vector3(uniformVector(generator, 3, -1.0, 1.0)));
  const Vector3 rate1 = uniformVector(generator, 3, -1.0, 1.0);
  const Vector3 rate2 = uniformVector(generator, 3, -1.0, 1.0);
  const Vector3 nudge = 1e-7 * Vector3(uniformVector(generator, 3, -1.0, 1.0));
  cases.push_back({"wu = wv", {a, a, rate1, rate2}});
  cases.push_back({"wu = -wv", {a, -a, rate1, rate2}});
  cases.push_back({"wu = wv, at rest", {a, a, Vector3::Zero(), Vector3::Zero()}});
  cases.push_back({"wu = -wv, at rest", {a, -a, Vector3::Zero(), Vector3::Zero()}});
  cases.push_back({"wu nearly wv", {a, a + nudge, rate1, rate2}});
  cases.push_back({"wu nearly -wv", {a, -a + nudge, rate1, rate2}});
  cases.push_back({"wu perpendicular to wv, moving", {a, b, rate1, rate2}});
  cases.push_back({"wu perpendicular to wv, at rest", {a, b, Vector3::Zero(), Vector3::Zero()}});
  cases.push_back(
      {"compressed and sheared", {0.6 * a.normalized(), 0.5 * (a + b).normalized(), rate1, rate2}});
  cases.push_back({"wv collapsed", {a, Vector3::Zero(), rate1, rate2}});
  cases.push_back({"collapsed", {Vector3::Zero(), Vector3::Zero(), rate1, rate2}});
  cases.push_back({"tiny", {1e-9 * a, 1e-9 * (a + b), rate1, rate2}});

  int indefinite = 0;
  for (const auto& [name, deformation] : cases) {
    INFO(name);
    const double area = triangle.constants.restArea;
    const Matrix6 exact = shear.evaluate(deformation, area, HessianMode::Exact).stiffness;
    const Matrix9 expected = triangle.map.transpose() * densePositivePart(exact) * triangle.map;
    const Matrix9 projected =
        expandedMatrix(contributionAt(noStretch, shear, HessianMode::PositiveSemidefinite, triangle,
                                      deformation, Vector6::Zero(), stiffnessOnly));
    CHECK(projected.allFinite());
    CHECK(relativeDifference(projected, expected) < 1e-9);
    CHECK(smallestEigenvalueRatio(projected) >= -1e-12);
    if (smallestEigenvalueRatio(exact) < -1e-6) ++indefinite;
  }
  // The projection had work to do: every random shear is indefinite before it.
  CHECK(indefinite >= 40);
}

TEST_CASE("membrane kernel's exact Jacobians are those of its own forces",
          "[energy][membrane][kernel]") {
  const StretchEnergy stretch{5000.0, 250.0, 0.9, 1.1};
  const ShearEnergy shear{500.0, 25.0};
  const SystemCoefficients forcesOnly = SystemCoefficients::forcesOnly();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    for (const StrainCase& strain : kStrainCases) {
      std::mt19937 generator(400 + seed);
      const Triangle triangle = randomTriangle(generator);
      const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
      const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
      // With forcesOnly, b is the element's force.
      auto minusForce = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& v) -> Eigen::VectorXd {
        return -expandedRightHandSide(contributionAt(stretch, shear, HessianMode::Exact, triangle,
                                                     triangleDeformation(triangle.constants, x, v),
                                                     Vector6::Zero(), forcesOnly));
      };
      const TriangleDeformation deformation =
          triangleDeformation(triangle.constants, positions, velocities);
      const Matrix9 stiffness =
          expandedMatrix(contributionAt(stretch, shear, HessianMode::Exact, triangle, deformation,
                                        Vector6::Zero(), {0.0, 0.0, 1.0, 0.0, 0.0}));
      const Matrix9 damping =
          expandedMatrix(contributionAt(stretch, shear, HessianMode::Exact, triangle, deformation,
                                        Vector6::Zero(), {0.0, 1.0, 0.0, 0.0, 0.0}));
      INFO(strain.name << ", seed " << seed);
      // -df/dx = K + the damping term the paper drops (element_test_support.h).
      CHECK_JACOBIAN_CLOSE(
          compareJacobian([&](const Eigen::VectorXd& x) { return minusForce(x, velocities); },
                          positions,
                          stiffness + stretchDroppedTerm(stretch, triangle, deformation) +
                              shearDroppedTerm(shear, triangle, deformation)),
          1e-6);
      CHECK_JACOBIAN_CLOSE(
          compareJacobian([&](const Eigen::VectorXd& v) { return minusForce(positions, v); },
                          velocities, damping),
          1e-6);
    }
  }
}
