// Per-element checks of the stretch and shear terms (../shared/docs/method.md section 7): the
// triangle constants, forces against finite differences of the energies, Jacobians against finite
// differences of the forces, and the positive semidefinite projection against a dense
// eigen-decomposition. Helpers shared with the other element tests: element_test_support.h.
//
// A triangle's terms work on F = [wu wv] (6-vector (wu; wv)); the tests map them to the three
// corners with G = dF/dx (6 x 9, blocks dwu_k I and dwv_k I), as force_model.cpp does:
// corner force = -G^T stress, corner matrix = G^T K_F G.

#include <string>
#include <utility>

#include "element_test_support.h"
#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"

using namespace largesteps::cloth;
using largesteps::testing::compareGradient;
using largesteps::testing::compareJacobian;
using largesteps::testing::cornerForce;
using largesteps::testing::deformedCorners;
using largesteps::testing::kStrainCases;
using largesteps::testing::MembraneTerm;
using largesteps::testing::membraneTerms;
using largesteps::testing::randomTriangle;
using largesteps::testing::relativeDifference;
using largesteps::testing::smallestEigenvalueRatio;
using largesteps::testing::StrainCase;
using largesteps::testing::Triangle;
using largesteps::testing::uniformVector;

namespace {

// PSD part by dense eigen-decomposition: negative eigenvalues set to zero.
Matrix6 densePositivePart(const Matrix6& symmetric) {
  const Eigen::SelfAdjointEigenSolver<Matrix6> eigen(symmetric);
  const Vector6 clamped = eigen.eigenvalues().cwiseMax(0.0);
  return eigen.eigenvectors() * clamped.asDiagonal() * eigen.eigenvectors().transpose();
}

}  // namespace

TEST_CASE("triangle constants give F = [dx1 dx2] times the inverse rest matrix", "[energy]") {
  std::mt19937 generator(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Triangle triangle = randomTriangle(generator);
    const Vector corners = uniformVector(generator, 9, -1.0, 1.0);
    Eigen::Matrix<double, 3, 2> sides;
    sides << corners.segment<3>(3) - corners.segment<3>(0),
        corners.segment<3>(6) - corners.segment<3>(0);
    Eigen::Matrix2d restSides;
    restSides << triangle.rest[1] - triangle.rest[0], triangle.rest[2] - triangle.rest[0];
    const Eigen::Matrix<double, 3, 2> expected = sides * restSides.inverse();
    const TriangleDeformation deformation =
        triangleDeformation(triangle.constants, corners, Vector::Zero(9));
    CHECK(relativeDifference(deformation.wu, expected.col(0)) < 1e-12);
    CHECK(relativeDifference(deformation.wv, expected.col(1)) < 1e-12);
    CHECK(triangle.constants.restArea == Approx(0.5 * std::abs(restSides.determinant())));
  }
}

TEST_CASE("stretch and shear forces are minus the energy gradient", "[energy][membrane]") {
  for (const double dampingRatio : {0.0, 0.05}) {
    for (const MembraneTerm& term : membraneTerms(dampingRatio)) {
      for (unsigned seed = 1; seed <= 4; ++seed) {
        for (const StrainCase& strain : kStrainCases) {
          std::mt19937 generator(seed);
          const Triangle triangle = randomTriangle(generator);
          const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
          const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
          const double area = triangle.constants.restArea;
          auto energy = [&](const Eigen::VectorXd& x) {
            return term
                .evaluate(triangleDeformation(triangle.constants, x, velocities), area,
                          HessianMode::Exact)
                .energy;
          };
          const MembraneResponse response =
              term.evaluate(triangleDeformation(triangle.constants, positions, velocities), area,
                            HessianMode::Exact);
          INFO(term.name << ", " << strain.name << ", seed " << seed << ", damping ratio "
                         << dampingRatio);
          // The states are what they are named: compressed (|w| < 1 on both axes), stretched
          // (|w| > 1 on both) or mixed.
          const TriangleDeformation deformation =
              triangleDeformation(triangle.constants, positions, velocities);
          const double lengthU = deformation.wu.norm(), lengthV = deformation.wv.norm();
          CAPTURE(lengthU, lengthV);
          if (strain.name == std::string("compressed"))
            CHECK((lengthU < 1.0 && lengthV < 1.0));
          if (strain.name == std::string("stretched"))
            CHECK((lengthU > 1.0 && lengthV > 1.0));
          // dE/dx = G^T elasticStress (the elastic force is its negative), with or without damping.
          CHECK_JACOBIAN_CLOSE(
              compareGradient(energy, positions, triangle.map.transpose() * response.elasticStress),
              1e-6);
          if (dampingRatio == 0.0)
            CHECK(response.dampingStress.isZero(0.0));
        }
      }
    }
  }
}

TEST_CASE("exact membrane stiffness is minus the force Jacobian less the dropped damping term",
          "[energy][membrane]") {
  for (const double dampingRatio : {0.0, 0.05}) {
    for (const MembraneTerm& term : membraneTerms(dampingRatio)) {
      for (unsigned seed = 1; seed <= 4; ++seed) {
        for (const StrainCase& strain : kStrainCases) {
          std::mt19937 generator(100 + seed);
          const Triangle triangle = randomTriangle(generator);
          const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
          const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
          const double area = triangle.constants.restArea;
          auto minusForce = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
            return -cornerForce(
                triangle, term.evaluate(triangleDeformation(triangle.constants, x, velocities),
                                        area, HessianMode::Exact));
          };
          auto minusForceOfVelocity = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
            return -cornerForce(
                triangle, term.evaluate(triangleDeformation(triangle.constants, positions, v), area,
                                        HessianMode::Exact));
          };
          const TriangleDeformation deformation =
              triangleDeformation(triangle.constants, positions, velocities);
          const MembraneResponse response = term.evaluate(deformation, area, HessianMode::Exact);
          const Matrix9 stiffness = triangle.map.transpose() * response.stiffness * triangle.map;
          const Matrix9 damping = triangle.map.transpose() * response.damping * triangle.map;
          INFO(term.name << ", " << strain.name << ", seed " << seed << ", damping ratio "
                         << dampingRatio);
          // -df/dx = G^T K_F G + kd a dC/dx (dCdot/dx)^T.
          CHECK_JACOBIAN_CLOSE(compareJacobian(minusForce, positions,
                                               stiffness + term.droppedTerm(triangle, deformation)),
                               1e-6);
          // -df/dv = G^T D_F G (the damping force is linear in v).
          CHECK_JACOBIAN_CLOSE(compareJacobian(minusForceOfVelocity, velocities, damping), 1e-6);
        }
      }
    }
  }
}

TEST_CASE("projected membrane stiffness is the positive semidefinite part of the exact one",
          "[energy][membrane][projection]") {
  for (const MembraneTerm& term : membraneTerms(0.05)) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      for (const StrainCase& strain : kStrainCases) {
        std::mt19937 generator(200 + seed);
        const Triangle triangle = randomTriangle(generator);
        const Vector positions = deformedCorners(triangle, strain, 0.01, generator);
        const Vector velocities = uniformVector(generator, 9, -1.0, 1.0);
        const TriangleDeformation deformation =
            triangleDeformation(triangle.constants, positions, velocities);
        const double area = triangle.constants.restArea;
        const MembraneResponse exact = term.evaluate(deformation, area, HessianMode::Exact);
        const MembraneResponse projected =
            term.evaluate(deformation, area, HessianMode::PositiveSemidefinite);
        const Matrix9 corner = triangle.map.transpose() * projected.stiffness * triangle.map;
        INFO(term.name << ", " << strain.name << ", seed " << seed);
        CHECK(relativeDifference(exact.stiffness, exact.stiffness.transpose()) < 1e-14);
        CHECK(relativeDifference(projected.stiffness, projected.stiffness.transpose()) < 1e-14);
        CHECK(relativeDifference(corner, corner.transpose()) < 1e-14);
        CHECK(smallestEigenvalueRatio(projected.stiffness) >= -1e-9);
        CHECK(smallestEigenvalueRatio(corner) >= -1e-9);
        CHECK(relativeDifference(projected.stiffness, densePositivePart(exact.stiffness)) < 1e-9);
        // The projection touches the stiffness only.
        CHECK(projected.energy == exact.energy);
        CHECK(projected.elasticStress == exact.elasticStress);
        CHECK(projected.damping == exact.damping);
        // Every case is sheared (sigma != 0), so the exact shear matrix is indefinite there and
        // the projection had work to do.
        if (term.name == "shear")
          CHECK(smallestEigenvalueRatio(exact.stiffness) < -1e-6);
      }
    }
  }
}

TEST_CASE("compression makes the exact stretch stiffness indefinite",
          "[energy][membrane][projection]") {
  std::mt19937 generator(5);
  const Triangle triangle = randomTriangle(generator);
  const Vector positions = deformedCorners(triangle, kStrainCases[0], 0.0, generator);
  const TriangleDeformation deformation =
      triangleDeformation(triangle.constants, positions, Vector::Zero(9));
  REQUIRE(deformation.wu.norm() < 1.0);
  REQUIRE(deformation.wv.norm() < 1.0);
  const StretchEnergy stretch{5000.0, 250.0};
  const Matrix6 exact =
      stretch.evaluate(deformation, triangle.constants.restArea, HessianMode::Exact).stiffness;
  const Matrix6 projected =
      stretch.evaluate(deformation, triangle.constants.restArea, HessianMode::PositiveSemidefinite)
          .stiffness;
  CHECK(smallestEigenvalueRatio(exact) < -1e-3);
  CHECK(smallestEigenvalueRatio(projected) >= -1e-9);
  CHECK(relativeDifference(projected, densePositivePart(exact)) < 1e-9);
}

TEST_CASE("projection keeps an exact membrane stiffness that is already positive semidefinite",
          "[energy][membrane][projection]") {
  std::mt19937 generator(7);
  const Triangle triangle = randomTriangle(generator);
  // Stretched, unsheared, at rest: stretch has k C >= 0 across, shear has C = 0.
  const Vector positions =
      deformedCorners(triangle, {"stretched unsheared", 1.2, 1.1, 0.0}, 0.0, generator);
  const TriangleDeformation deformation =
      triangleDeformation(triangle.constants, positions, Vector::Zero(9));
  for (const MembraneTerm& term : membraneTerms(0.05)) {
    INFO(term.name);
    const Matrix6 exact =
        term.evaluate(deformation, triangle.constants.restArea, HessianMode::Exact).stiffness;
    const Matrix6 projected =
        term.evaluate(deformation, triangle.constants.restArea, HessianMode::PositiveSemidefinite)
            .stiffness;
    CHECK(smallestEigenvalueRatio(exact) >= -1e-12);
    CHECK(relativeDifference(projected, exact) < 1e-12);
  }
}

TEST_CASE("shear projection handles its degenerate eigenbases", "[energy][membrane][projection]") {
  // g = (wv; wu) lies wholly in one eigenspace of J when wu = +-wv; the condition rate alone
  // makes sigma nonzero when wu is perpendicular to wv but moving.
  std::mt19937 generator(3);
  const Vector3 a = uniformVector(generator, 3, -1.0, 1.0);
  const Vector3 b = a.cross(Vector3(uniformVector(generator, 3, -1.0, 1.0)));
  const Vector3 rate1 = uniformVector(generator, 3, -1.0, 1.0);
  const Vector3 rate2 = uniformVector(generator, 3, -1.0, 1.0);
  const std::pair<const char*, TriangleDeformation> cases[] = {
      {"wu = wv", {a, a, rate1, rate2}},
      {"wu = -wv", {a, -a, rate1, rate2}},
      {"wu = wv, at rest", {a, a, Vector3::Zero(), Vector3::Zero()}},
      {"wu perpendicular to wv, moving", {a, b, rate1, rate2}},
      {"wu perpendicular to wv, at rest", {a, b, Vector3::Zero(), Vector3::Zero()}},
      {"collapsed", {Vector3::Zero(), Vector3::Zero(), rate1, rate2}}};
  const ShearEnergy shear{500.0, 25.0};
  for (const auto& [name, deformation] : cases) {
    INFO(name);
    const Matrix6 exact = shear.evaluate(deformation, 0.02, HessianMode::Exact).stiffness;
    const Matrix6 projected =
        shear.evaluate(deformation, 0.02, HessianMode::PositiveSemidefinite).stiffness;
    CHECK(projected.allFinite());
    CHECK(relativeDifference(projected, densePositivePart(exact)) < 1e-9);
  }
}
