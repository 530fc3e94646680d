// Checks of the quadratic bend energy (quadratic_bend_energy.h): its force against finite
// differences of the energy, its constant stiffness against finite differences of the force, the
// damping's Jacobian and the bound A takes for it, invariants (rigid motions, in-plane
// deformations, zero net force and torque), equality with the paper's angle energy for small
// folds, and the solver's assembly of it against the stencils summed one by one.

#include <cmath>

#include "element_test_support.h"
#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"
#include "largesteps/cloth/quadratic_bend_energy.h"

using namespace largesteps::cloth;
using largesteps::testing::compareGradient;
using largesteps::testing::compareJacobian;
using largesteps::testing::foldedStencil;
using largesteps::testing::randomRotation;
using largesteps::testing::randomShape;
using largesteps::testing::rigidlyMoved;
using largesteps::testing::StencilShape;
using largesteps::testing::uniform;
using largesteps::testing::uniformVector;

namespace {

const QuadraticBendEnergy kQuadratic{0.7, 0.05};  // N m and N m s

// The flat rest stencil of a shape (foldedStencil's layout) and its weights K and scale w.
struct RestStencil {
  std::array<double, 4> weights;
  double scale;
};

RestStencil restOf(const StencilShape& shape) {
  const Vector12 flat = foldedStencil(shape, 0.0, 0.0);
  const auto planar = [&](int corner) {
    return Vector2(flat(3 * corner), flat(3 * corner + 1));
  };
  const double areaA = 0.5 * shape.edgeLength * shape.heightA;
  const double areaB = 0.5 * shape.edgeLength * shape.heightB;
  return {quadraticBendWeights({planar(0), planar(1), planar(2)},
                               {planar(0), planar(1), planar(3)}),
          1.0 / (areaA + areaB)};
}

Eigen::MatrixXd constantBlocks(const std::array<double, 4>& weights, double scale) {
  Eigen::MatrixXd blocks = Eigen::MatrixXd::Zero(12, 12);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      blocks.block<3, 3>(3 * a, 3 * b) = scale * weights[a] * weights[b] * Matrix3::Identity();
  return blocks;
}

}  // namespace

TEST_CASE("quadratic bend: force is minus the energy's gradient, stiffness minus the force's "
          "Jacobian (exact and constant)",
          "[energy][bend]") {
  std::mt19937 generator(41);
  for (int trial = 0; trial < 8; ++trial) {
    const StencilShape shape = randomShape(generator);
    const RestStencil rest = restOf(shape);
    const Vector12 x = rigidlyMoved(
        foldedStencil(shape, uniform(generator, -1.2, 1.2), uniform(generator, -1.2, 1.2)),
        randomRotation(generator), uniformVector(generator, 3, -1.0, 1.0));
    const Vector12 still = Vector12::Zero();
    INFO("trial " << trial);
    const auto energy = [&](const Eigen::VectorXd& p) {
      return kQuadratic.evaluate(p, still, rest.weights, rest.scale).energy;
    };
    const auto force = [&](const Eigen::VectorXd& p) -> Eigen::VectorXd {
      return kQuadratic.evaluate(p, still, rest.weights, rest.scale).force;
    };
    const QuadraticBendResponse response = kQuadratic.evaluate(x, still, rest.weights, rest.scale);
    const auto gradient = compareGradient(energy, x, -response.force);
    CHECK(gradient.relativeError < 1e-7);
    const auto stiffness =
        compareJacobian(force, x, -constantBlocks(rest.weights, response.stiffnessScale));
    CHECK(stiffness.relativeError < 1e-8);
  }
}

TEST_CASE("quadratic bend: the damping acts on the condition's magnitude, and the isotropic "
          "blocks A takes bound its Jacobian from above",
          "[energy][bend]") {
  std::mt19937 generator(42);
  for (int trial = 0; trial < 8; ++trial) {
    const StencilShape shape = randomShape(generator);
    const RestStencil rest = restOf(shape);
    const Vector12 x = foldedStencil(shape, uniform(generator, 0.2, 1.0), uniform(generator, -1.0, -0.2));
    const Vector12 v = uniformVector(generator, 12, -1.0, 1.0);
    INFO("trial " << trial);
    const auto force = [&](const Eigen::VectorXd& velocity) -> Eigen::VectorXd {
      return kQuadratic.evaluate(x, velocity, rest.weights, rest.scale).force;
    };
    const QuadraticBendResponse response = kQuadratic.evaluate(x, v, rest.weights, rest.scale);
    // Exact: -df/dv = k_d w K K^T (x) C^ C^^T.
    const Vector3 direction = response.condition.normalized();
    Eigen::MatrixXd exact = Eigen::MatrixXd::Zero(12, 12);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        exact.block<3, 3>(3 * a, 3 * b) = response.dampingScale * rest.weights[a] *
                                          rest.weights[b] * direction * direction.transpose();
    CHECK(compareJacobian(force, v, -exact).relativeError < 1e-8);
    // A's isotropic blocks minus the exact Jacobian are positive semidefinite.
    const Eigen::MatrixXd gap = constantBlocks(rest.weights, response.dampingScale) - exact;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(gap);
    CHECK(eigen.eigenvalues().minCoeff() > -1e-12 * eigen.eigenvalues().cwiseAbs().maxCoeff());
  }
}

TEST_CASE("quadratic bend: invariant under rigid motion, zero for in-plane deformation, no net "
          "force or torque, no damping of a rigid rotation",
          "[energy][bend][invariants]") {
  std::mt19937 generator(43);
  for (int trial = 0; trial < 8; ++trial) {
    const StencilShape shape = randomShape(generator);
    const RestStencil rest = restOf(shape);
    const Vector12 bent = foldedStencil(shape, uniform(generator, -1.2, 1.2), 0.3);
    const Matrix3 rotation = randomRotation(generator);
    const Vector3 offset = uniformVector(generator, 3, -2.0, 2.0);
    const Vector12 still = Vector12::Zero();
    INFO("trial " << trial);
    const double energy = kQuadratic.evaluate(bent, still, rest.weights, rest.scale).energy;
    CHECK(kQuadratic.evaluate(rigidlyMoved(bent, rotation, offset), still, rest.weights,
                              rest.scale)
              .energy == Approx(energy).epsilon(1e-12));
    // An affine map of the flat stencil within its plane (stretch and shear) does not bend it.
    Matrix3 inPlane = Matrix3::Identity();
    inPlane.block<2, 2>(0, 0) << uniform(generator, 0.7, 1.3), uniform(generator, -0.3, 0.3),
        uniform(generator, -0.3, 0.3), uniform(generator, 0.7, 1.3);
    const Vector12 stretched = rigidlyMoved(foldedStencil(shape, 0.0, 0.0), inPlane, offset);
    CHECK(kQuadratic.evaluate(stretched, still, rest.weights, rest.scale).energy < 1e-24);
    // Random state: forces sum to zero and have no net torque.
    const Vector12 v = uniformVector(generator, 12, -1.0, 1.0);
    const Vector12 f = kQuadratic.evaluate(bent, v, rest.weights, rest.scale).force;
    Vector3 total = Vector3::Zero(), torque = Vector3::Zero();
    for (int k = 0; k < 4; ++k) {
      total += f.segment<3>(3 * k);
      torque += bent.segment<3>(3 * k).cross(f.segment<3>(3 * k));
    }
    CHECK(total.norm() < 1e-12 * f.norm());
    CHECK(torque.norm() < 1e-12 * f.norm());
    // Spinning rigidly: the damping adds nothing to the elastic force.
    const Vector3 spin = uniformVector(generator, 3, -3.0, 3.0);
    Vector12 rigid;
    for (int k = 0; k < 4; ++k) rigid.segment<3>(3 * k) = spin.cross(bent.segment<3>(3 * k));
    const Vector12 spinning = kQuadratic.evaluate(bent, rigid, rest.weights, rest.scale).force;
    const Vector12 elastic = kQuadratic.evaluate(bent, still, rest.weights, rest.scale).force;
    CHECK((spinning - elastic).norm() < 1e-12 * elastic.norm());
  }
}

TEST_CASE("quadratic bend: the paper's angle energy for small folds, 4 sin^2(theta/2) / theta^2 "
          "of it for large",
          "[energy][bend]") {
  std::mt19937 generator(44);
  const BendEnergy angle{kQuadratic.stiffness, kQuadratic.dampingCoefficient};
  for (int trial = 0; trial < 6; ++trial) {
    const StencilShape shape = randomShape(generator);
    const RestStencil rest = restOf(shape);
    const double areaA = 0.5 * shape.edgeLength * shape.heightA;
    const double areaB = 0.5 * shape.edgeLength * shape.heightB;
    const double scale = shape.edgeLength * shape.edgeLength / (areaA + areaB);
    for (const double fold : {1e-3, 0.1, 1.0, 2.5}) {
      INFO("trial " << trial << ", fold " << fold);
      const Vector12 x = foldedStencil(shape, 0.0, fold);
      const double quadratic =
          kQuadratic.evaluate(x, Vector12::Zero(), rest.weights, rest.scale).energy;
      const double paper = angle.evaluate(x, Vector12::Zero(), scale, 0.0).energy;
      const double half = 0.5 * fold;
      CHECK(quadratic / paper == Approx(std::pow(std::sin(half) / half, 2)).epsilon(1e-10));
    }
  }
}

TEST_CASE("quadratic bend: the solver's assembly equals the stencils summed one by one",
          "[energy][bend][assembly]") {
  // The constant weights on the matrix pattern (ClothAsset::bendWeights) and the per-stencil
  // damping (ElementBuffers) against QuadraticBendEnergy::evaluate on every stencil of a bent,
  // moving sheet, with backward Euler's coefficients.
  TriangleMesh mesh = makeGridSheet(6, 0.5, 0.4, Vector3::Zero(), Vector3::UnitY());
  std::mt19937 generator(45);
  for (Vector3& x : mesh.positions) {
    x.z() = 0.1 * std::sin(6.0 * x.x()) + 0.05 * std::cos(7.0 * x.y());
    x += uniformVector(generator, 3, -0.005, 0.005);
  }
  const auto asset = ClothAsset::fromMesh(mesh);
  const Index n = asset->particleCount();
  // The weights are symmetric to the last bit, and sum to zero along each row (sum K = 0).
  const std::vector<double>& weights = asset->bendWeights();
  const BlockSparsityPattern& pattern = *asset->pattern();
  for (Index row = 0; row < pattern.rows; ++row) {
    double rowSum = 0.0, rowScale = 0.0;
    for (Index slot = pattern.rowStart[row]; slot < pattern.rowStart[row + 1]; ++slot) {
      REQUIRE(weights[slot] == weights[asset->transposeSlots()[slot]]);
      rowSum += weights[slot];
      rowScale = std::max(rowScale, std::abs(weights[slot]));
    }
    CHECK(std::abs(rowSum) < 1e-12 * rowScale);
  }
  ClothMaterial material;
  material.stretchStiffness = 1e-9;  // the membrane out of the way (tiny, not zero)
  material.shearStiffness = 0.0;
  material.stretchDampingRatio = 0.0;
  material.shearDampingRatio = 0.0;
  material.bendModel = BendModel::Quadratic;
  material.bendStiffness = 0.7;
  material.bendDampingRatio = 0.1;
  const ForceModel model = ForceModel::fromMaterial(material);
  Vector x(3 * n), v = uniformVector(generator, 3 * n, -0.5, 0.5);
  for (Index p = 0; p < n; ++p) particle(x, p) = mesh.positions[p];
  const double h = 0.02;
  const SystemCoefficients coefficients = SystemCoefficients::backwardEuler(h);
  const Vector w = h * v;
  ElementBuffers buffers;
  buffers.resize(*asset);
  evaluateElements(*asset, model, x, v, w, coefficients, buffers, 1);
  BlockSparseMatrix matrix(asset->pattern());
  Vector b;
  const std::vector<double> noMass(n, 0.0);
  assembleSystem(*asset, buffers, coefficients, noMass, Vector::Zero(3 * n), &matrix, b, 1);

  // The membrane's share, assembled alone, is taken off.
  ClothMaterial membraneOnly = material;
  membraneOnly.bendStiffness = 0.0;
  ElementBuffers membraneBuffers;
  membraneBuffers.resize(*asset);
  evaluateElements(*asset, ForceModel::fromMaterial(membraneOnly), x, v, w, coefficients,
                   membraneBuffers, 1);
  BlockSparseMatrix membraneMatrix(asset->pattern());
  Vector membraneB;
  assembleSystem(*asset, membraneBuffers, coefficients, noMass, Vector::Zero(3 * n),
                 &membraneMatrix, membraneB, 1);

  Eigen::MatrixXd expectedMatrix = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  Vector expectedB = Vector::Zero(3 * n);
  for (const BendConstants& bend : asset->bends()) {
    Vector12 xs, vs, ws;
    for (int k = 0; k < 4; ++k) {
      xs.segment<3>(3 * k) = particle(x, bend.particles[k]);
      vs.segment<3>(3 * k) = particle(v, bend.particles[k]);
      ws.segment<3>(3 * k) = particle(w, bend.particles[k]);
    }
    const QuadraticBendResponse r =
        model.quadraticBend.evaluate(xs, vs, bend.curvatureWeights, bend.curvatureScale);
    // b = h (f - K w) with K = stiffnessScale K K^T (x) I3; A = h D + h^2 K.
    Vector3 stiffW = Vector3::Zero();
    for (int k = 0; k < 4; ++k) stiffW += bend.curvatureWeights[k] * ws.segment<3>(3 * k);
    for (int a = 0; a < 4; ++a) {
      particle(expectedB, bend.particles[a]) +=
          h * (r.force.segment<3>(3 * a) -
               r.stiffnessScale * bend.curvatureWeights[a] * stiffW);
      for (int c = 0; c < 4; ++c) {
        expectedMatrix.block<3, 3>(3 * bend.particles[a], 3 * bend.particles[c]) +=
            (h * r.dampingScale + h * h * r.stiffnessScale) * bend.curvatureWeights[a] *
            bend.curvatureWeights[c] * Matrix3::Identity();
      }
    }
  }
  const Eigen::MatrixXd gotMatrix = matrix.toDense() - membraneMatrix.toDense();
  const Vector gotB = b - membraneB;
  CHECK((gotMatrix - expectedMatrix).norm() < 1e-12 * expectedMatrix.norm());
  CHECK((gotB - expectedB).norm() < 1e-12 * expectedB.norm());
  CHECK(expectedB.norm() > 0.0);
  CHECK(internalEnergy(*asset, model, x) > 0.0);
}
