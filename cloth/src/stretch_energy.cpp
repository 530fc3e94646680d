#include "largesteps/cloth/stretch_energy.h"

#include <algorithm>

namespace largesteps::cloth {
namespace {

// Below this length (dimensionless) the direction of w is undefined; the triangle has collapsed
// along that axis. The condition is then treated as constant (no force from this direction).
constexpr double kDegenerateLength = 1e-12;

// One direction's condition C = |w| - b, its force map and Jacobians, written into the rows
// `offset .. offset+2` of the 6-vector layout (0 for wu, 3 for wv).
void addDirection(const Vector3& w, const Vector3& wRate, double rest, double restArea,
                  double stiffness, double dampingCoefficient, HessianMode mode, int offset,
                  MembraneResponse& response) {
  const double length = w.norm();
  if (length < kDegenerateLength) {
    return;
  }
  const Vector3 direction = w / length;
  const double condition = length - rest;
  const double conditionRate = direction.dot(wRate);

  response.energy += 0.5 * restArea * stiffness * condition * condition;
  response.elasticStress.segment<3>(offset) += restArea * stiffness * condition * direction;
  response.dampingStress.segment<3>(offset) +=
      restArea * dampingCoefficient * conditionRate * direction;

  const Matrix3 along = direction * direction.transpose();
  const Matrix3 across = Matrix3::Identity() - along;
  double acrossCoefficient = stiffness * condition + dampingCoefficient * conditionRate;
  if (mode == HessianMode::PositiveSemidefinite) {
    acrossCoefficient = std::max(acrossCoefficient, 0.0);
  }
  response.stiffness.block<3, 3>(offset, offset) +=
      restArea * (stiffness * along + (acrossCoefficient / length) * across);
  response.damping.block<3, 3>(offset, offset) += restArea * dampingCoefficient * along;
}

}  // namespace

MembraneResponse StretchEnergy::evaluate(const TriangleDeformation& deformation, double restArea,
                                         HessianMode mode) const {
  MembraneResponse response;
  addDirection(deformation.wu, deformation.wuRate, restU, restArea, stiffness, dampingCoefficient,
               mode, 0, response);
  addDirection(deformation.wv, deformation.wvRate, restV, restArea, stiffness, dampingCoefficient,
               mode, 3, response);
  return response;
}

}  // namespace largesteps::cloth
