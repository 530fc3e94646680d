#include "largesteps/cloth/shear_energy.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace largesteps::cloth {
namespace {

// A unit vector along `preferred`, or along `fallback`, or any unit vector: used to complete the
// eigenbasis when g has no component in one of the two eigenspaces of J.
Vector3 unitOr(const Vector3& preferred, const Vector3& fallback) {
  const double tiny = 1e-300;
  if (preferred.squaredNorm() > tiny)
    return preferred.normalized();
  if (fallback.squaredNorm() > tiny)
    return fallback.normalized();
  return Vector3::UnitX();
}

// Positive semidefinite part of k g g^T + sigma J (the shear_energy.h derivation).
Matrix6 projectedShearStiffness(const Vector6& scaledGradient, double sigma) {
  const double inverseRoot2 = 1.0 / std::sqrt(2.0);
  const Vector3 gu = scaledGradient.head<3>();
  const Vector3 gv = scaledGradient.tail<3>();
  // Coordinates of g in the +1 eigenspace (e, e)/sqrt2 and the -1 eigenspace (e, -e)/sqrt2.
  const Vector3 plusPart = inverseRoot2 * (gu + gv);
  const Vector3 minusPart = inverseRoot2 * (gu - gv);
  const Vector3 plusDirection = unitOr(plusPart, minusPart);
  const Vector3 minusDirection = unitOr(minusPart, plusPart);
  auto lift = [&](const Vector3& a, double sign) {
    Vector6 lifted;
    lifted << inverseRoot2 * a, sign * inverseRoot2 * a;
    return lifted;
  };
  Eigen::Matrix<double, 6, 3> plusBasis, minusBasis;
  for (int axis = 0; axis < 3; ++axis) {
    plusBasis.col(axis) = lift(Vector3::Unit(axis), 1.0);
    minusBasis.col(axis) = lift(Vector3::Unit(axis), -1.0);
  }

  Matrix6 result = Matrix6::Zero();
  // +sigma on the +1 eigenspace orthogonal to g, -sigma on the -1 eigenspace orthogonal to g.
  if (sigma > 0.0) {
    const Matrix3 rest = Matrix3::Identity() - plusDirection * plusDirection.transpose();
    result += sigma * plusBasis * rest * plusBasis.transpose();
  } else if (sigma < 0.0) {
    const Matrix3 rest = Matrix3::Identity() - minusDirection * minusDirection.transpose();
    result += -sigma * minusBasis * rest * minusBasis.transpose();
  }
  // The 2x2 block on span{p, m}, p = lift(plusDirection, +1), m = lift(minusDirection, -1).
  const double plusLength = plusPart.dot(plusDirection);
  const double minusLength = minusPart.dot(minusDirection);
  Eigen::Matrix2d block;
  block << sigma + plusLength * plusLength, plusLength * minusLength, plusLength * minusLength,
      -sigma + minusLength * minusLength;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(block);
  Eigen::Matrix<double, 6, 2> planeBasis;
  planeBasis.col(0) = lift(plusDirection, 1.0);
  planeBasis.col(1) = lift(minusDirection, -1.0);
  for (int i = 0; i < 2; ++i) {
    const double value = eigen.eigenvalues()(i);
    if (value > 0.0) {
      const Vector6 vector = planeBasis * eigen.eigenvectors().col(i);
      result += value * vector * vector.transpose();
    }
  }
  return result;
}

}  // namespace

MembraneResponse ShearEnergy::evaluate(const TriangleDeformation& deformation, double restArea,
                                       HessianMode mode) const {
  MembraneResponse response;
  Vector6 gradient;  // dC/dF = (wv; wu)
  gradient << deformation.wv, deformation.wu;
  const double condition = deformation.wu.dot(deformation.wv);
  const double conditionRate =
      deformation.wuRate.dot(deformation.wv) + deformation.wu.dot(deformation.wvRate);

  response.energy = 0.5 * restArea * stiffness * condition * condition;
  response.elasticStress = restArea * stiffness * condition * gradient;
  response.dampingStress = restArea * dampingCoefficient * conditionRate * gradient;
  response.damping = restArea * dampingCoefficient * gradient * gradient.transpose();

  const double sigma = stiffness * condition + dampingCoefficient * conditionRate;
  if (mode == HessianMode::PositiveSemidefinite) {
    response.stiffness = restArea * projectedShearStiffness(std::sqrt(stiffness) * gradient, sigma);
  } else {
    Matrix6 swap = Matrix6::Zero();
    swap.block<3, 3>(0, 3) = Matrix3::Identity();
    swap.block<3, 3>(3, 0) = Matrix3::Identity();
    response.stiffness = restArea * (stiffness * gradient * gradient.transpose() + sigma * swap);
  }
  return response;
}

}  // namespace largesteps::cloth
