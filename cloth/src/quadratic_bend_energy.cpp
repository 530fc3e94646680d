#include "largesteps/cloth/quadratic_bend_energy.h"

#include <cmath>

namespace largesteps::cloth {
namespace {

// cot of the angle at `corner` of the triangle (corner, first, second).
double cotangentAt(const Vector2& corner, const Vector2& first, const Vector2& second) {
  const Vector2 a = first - corner, b = second - corner;
  const double cross = a.x() * b.y() - a.y() * b.x();
  return a.dot(b) / std::abs(cross);
}

}  // namespace

Vector3 quadraticBendDamping(const Vector3& condition, const Vector3& rate, double dampingScale) {
  const double squaredLength = condition.squaredNorm();
  if (!(squaredLength > 1e-300))
    return Vector3::Zero();
  return (-dampingScale * condition.dot(rate) / squaredLength) * condition;
}

std::array<double, 4> quadraticBendWeights(const std::array<Vector2, 3>& wingA,
                                           const std::array<Vector2, 3>& wingB) {
  const double a0 = cotangentAt(wingA[0], wingA[1], wingA[2]);
  const double a1 = cotangentAt(wingA[1], wingA[0], wingA[2]);
  const double b0 = cotangentAt(wingB[0], wingB[1], wingB[2]);
  const double b1 = cotangentAt(wingB[1], wingB[0], wingB[2]);
  return {a1 + b1, a0 + b0, -(a0 + a1), -(b0 + b1)};
}

QuadraticBendResponse QuadraticBendEnergy::evaluate(const Vector12& positions,
                                                    const Vector12& velocities,
                                                    const std::array<double, 4>& weights,
                                                    double scale) const {
  QuadraticBendResponse response;
  Vector3 rate = Vector3::Zero();  // Cdot, m/s
  for (int corner = 0; corner < 4; ++corner) {
    response.condition += weights[corner] * positions.segment<3>(3 * corner);
    rate += weights[corner] * velocities.segment<3>(3 * corner);
  }
  response.energy = 0.5 * stiffness * scale * response.condition.squaredNorm();
  // f_a = -K_a (k w C - damping).
  const Vector3 load =
      stiffness * scale * response.condition -
      quadraticBendDamping(response.condition, rate, dampingCoefficient * scale);
  for (int corner = 0; corner < 4; ++corner)
    response.force.segment<3>(3 * corner) = -weights[corner] * load;
  response.stiffnessScale = stiffness * scale;
  response.dampingScale = dampingCoefficient * scale;
  return response;
}

}  // namespace largesteps::cloth
