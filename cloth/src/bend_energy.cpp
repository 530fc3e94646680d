#include "largesteps/cloth/bend_energy.h"

#include <cmath>

namespace largesteps::cloth {
namespace {

// atan2(y, x) (rad). A cloth's stencils are nearly flat almost everywhere, so the common case
// x > 0, |y| <= x / 8 (|angle| < 0.125 rad) takes the Taylor series of atan at z = y / x,
//   atan z = z (1 - z^2/3 + z^4/5 - ... + z^16/17),
// whose next term is below 1e-18 of the sum there: the result is within one unit in the last
// place of std::atan2's (tests/bend_energy_test.cpp) at a fifth of its cost. Every other case
// goes to std::atan2.
inline double stencilAngle(double y, double x) {
  if (!(x > 0.0) || !(8.0 * std::abs(y) <= x)) return std::atan2(y, x);
  // (-1)^n / (2n + 1), n = 0..8.
  constexpr double kCoefficients[9] = {1.0,        -1.0 / 3.0,  1.0 / 5.0,  -1.0 / 7.0, 1.0 / 9.0,
                                       -1.0 / 11.0, 1.0 / 13.0, -1.0 / 15.0, 1.0 / 17.0};
  const double z = y / x;
  const double square = z * z;
  double series = kCoefficients[8];
  for (int n = 7; n >= 1; --n) series = kCoefficients[n] + square * series;
  // z plus a correction below 1% of it: the rounding of z dominates the error.
  return z + z * (square * series);
}

// The angle and its gradient of the stencil with corners x0..x3 (3 doubles each), written to
// `angle` and `gradient`; false, with nothing written, when a wing has collapsed and so has no
// normal (it then carries no bending). Plain arithmetic on doubles: the kernel below runs this
// for every stencil of every step.
inline bool stencilGeometry(const double* x0, const double* x1, const double* x2, const double* x3,
                            double& angle, std::array<Vector3, 4>& gradient) {
  const double edge[3] = {x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]};
  const double sideA[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
  const double sideB[3] = {x3[0] - x0[0], x3[1] - x0[1], x3[2] - x0[2]};
  // Area-weighted normals nA = e x sideA and nB = sideB x e, oriented so that both agree when
  // the stencil lies flat with x2 and x3 on opposite sides of the edge (independent of the
  // triangles' winding in the mesh).
  const double normalA[3] = {edge[1] * sideA[2] - edge[2] * sideA[1],
                             edge[2] * sideA[0] - edge[0] * sideA[2],
                             edge[0] * sideA[1] - edge[1] * sideA[0]};
  const double normalB[3] = {sideB[1] * edge[2] - sideB[2] * edge[1],
                             sideB[2] * edge[0] - sideB[0] * edge[2],
                             sideB[0] * edge[1] - sideB[1] * edge[0]};
  const auto dot = [](const double* a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  const double edgeLengthSquared = dot(edge, edge);
  const double normalALengthSquared = dot(normalA, normalA);
  const double normalBLengthSquared = dot(normalB, normalB);
  const double tiny = 1e-300;
  if (edgeLengthSquared < tiny || normalALengthSquared < tiny || normalBLengthSquared < tiny) {
    return false;
  }
  const double edgeLength = std::sqrt(edgeLengthSquared);
  // sin theta = (nA^ x nB^) . e^ and cos theta = nA^ . nB^, both times |nA| |nB| > 0, which
  // atan2 ignores: (nA x nB) . e = -((e x sideA) . sideB) |e|^2, since
  // (e x a) x (b x e) = -((e x a) . b) e. No normal needs normalising.
  angle = stencilAngle(-dot(normalA, sideB) * edgeLength, dot(normalA, normalB));
  // |normal| = |e| h, so n^/h = normal |e| / |normal|^2.
  const double scaleA = -edgeLength / normalALengthSquared;
  const double scaleB = -edgeLength / normalBLengthSquared;
  const double inverseEdgeLengthSquared = 1.0 / edgeLengthSquared;
  const double tA = dot(sideA, edge) * inverseEdgeLengthSquared;
  const double tB = dot(sideB, edge) * inverseEdgeLengthSquared;
  for (int axis = 0; axis < 3; ++axis) {
    const double gradient2 = scaleA * normalA[axis];
    const double gradient3 = scaleB * normalB[axis];
    gradient[0][axis] = (tA - 1.0) * gradient2 + (tB - 1.0) * gradient3;
    gradient[1][axis] = -tA * gradient2 - tB * gradient3;
    gradient[2][axis] = gradient2;
    gradient[3][axis] = gradient3;
  }
  return true;
}

}  // namespace

double bendAngle(const Vector12& positions) {
  const double* x = positions.data();
  double angle = 0.0;
  std::array<Vector3, 4> gradient;
  stencilGeometry(x, x + 3, x + 6, x + 9, angle, gradient);
  return angle;
}

BendResponse BendEnergy::evaluate(const Vector12& positions, const Vector12& velocities,
                                  double energyScale, double restAngle) const {
  BendResponse response;
  const double* x = positions.data();
  double angle = 0.0;
  std::array<Vector3, 4> gradient;
  if (!stencilGeometry(x, x + 3, x + 6, x + 9, angle, gradient)) {
    return response;
  }
  for (int corner = 0; corner < 4; ++corner) {
    response.angleGradient.segment<3>(3 * corner) = gradient[corner];
  }
  const double condition = angle - restAngle;
  const double conditionRate = response.angleGradient.dot(velocities);
  response.angle = angle;
  response.energy = 0.5 * energyScale * stiffness * condition * condition;
  response.forceMagnitude =
      energyScale * (stiffness * condition + dampingCoefficient * conditionRate);
  response.force = -response.forceMagnitude * response.angleGradient;
  response.stiffnessScale = energyScale * stiffness;
  response.dampingScale = energyScale * dampingCoefficient;
  return response;
}

void evaluateBendElements(const BendEnergy& bend, const std::vector<BendConstants>& stencils,
                          Index begin, Index end, const Vector& positions, const Vector& velocities,
                          const Vector& correction, const SystemCoefficients& coefficients,
                          std::vector<BendContribution>& contributions) {
  const bool correct = coefficients.correctionScale != 0.0;
  const double* x = positions.data();
  const double* v = velocities.data();
  const double* w = correct ? correction.data() : nullptr;
  for (Index e = begin; e < end; ++e) {
    const BendConstants& stencil = stencils[e];
    const auto& corners = stencil.particles;
    const Index index[4] = {3 * corners[0], 3 * corners[1], 3 * corners[2], 3 * corners[3]};
    BendContribution& contribution = contributions[e];
    auto& g = contribution.angleGradient;
    double angle = 0.0;
    if (!stencilGeometry(x + index[0], x + index[1], x + index[2], x + index[3], angle, g)) {
      for (Vector3& corner : g) corner.setZero();
      contribution.rightHandSide = 0.0;
      contribution.matrixScale = 0.0;
      continue;
    }
    double conditionRate = 0.0;  // thetaDot = g . v, 1/s
    for (int corner = 0; corner < 4; ++corner) {
      const double* vc = v + index[corner];
      conditionRate += g[corner][0] * vc[0] + g[corner][1] * vc[1] + g[corner][2] * vc[2];
    }
    const double scale = stencil.energyScale;
    const double stiffnessScale = scale * bend.stiffness;
    const double dampingScale = scale * bend.dampingCoefficient;
    // force = -(s (k (theta - theta0) + kd thetaDot)) g, so b_e = -(forceScale that + the
    // correction's s k g . w) g.
    double rightHandSide =
        coefficients.forceScale * (scale * (bend.stiffness * (angle - stencil.restAngle) +
                                            bend.dampingCoefficient * conditionRate));
    if (correct) {
      double correctionRate = 0.0;
      for (int corner = 0; corner < 4; ++corner) {
        const double* wc = w + index[corner];
        correctionRate += g[corner][0] * wc[0] + g[corner][1] * wc[1] + g[corner][2] * wc[2];
      }
      rightHandSide += coefficients.correctionScale * stiffnessScale * correctionRate;
    }
    contribution.rightHandSide = rightHandSide;
    contribution.matrixScale =
        coefficients.dampingScale * dampingScale + coefficients.stiffnessScale * stiffnessScale;
  }
}

}  // namespace largesteps::cloth
