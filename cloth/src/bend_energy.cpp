#include "largesteps/cloth/bend_energy.h"

#include <cmath>

namespace largesteps::cloth {
namespace {

struct StencilGeometry {
  bool valid = false;
  double angle = 0.0;
  Vector12 angleGradient = Vector12::Zero();
};

StencilGeometry stencilGeometry(const Vector12& positions) {
  const Vector3 x0 = positions.segment<3>(0);
  const Vector3 x1 = positions.segment<3>(3);
  const Vector3 x2 = positions.segment<3>(6);
  const Vector3 x3 = positions.segment<3>(9);
  const Vector3 edge = x1 - x0;
  // Area-weighted normals, oriented so that both agree when the stencil lies flat with x2 and
  // x3 on opposite sides of the edge (independent of the triangles' winding in the mesh).
  const Vector3 normalA = edge.cross(x2 - x0);
  const Vector3 normalB = (x3 - x0).cross(edge);
  const double edgeLengthSquared = edge.squaredNorm();
  const double normalALengthSquared = normalA.squaredNorm();
  const double normalBLengthSquared = normalB.squaredNorm();
  StencilGeometry geometry;
  // A collapsed wing has no normal; it then carries no bending (valid stays false).
  const double tiny = 1e-300;
  if (edgeLengthSquared < tiny || normalALengthSquared < tiny || normalBLengthSquared < tiny) {
    return geometry;
  }
  const double edgeLength = std::sqrt(edgeLengthSquared);
  const Vector3 unitA = normalA / std::sqrt(normalALengthSquared);
  const Vector3 unitB = normalB / std::sqrt(normalBLengthSquared);
  geometry.angle = std::atan2(unitA.cross(unitB).dot(edge) / edgeLength, unitA.dot(unitB));
  // |normal| = |e| h, so n^/h = normal |e| / |normal|^2.
  const Vector3 gradient2 = -edgeLength / normalALengthSquared * normalA;
  const Vector3 gradient3 = -edgeLength / normalBLengthSquared * normalB;
  const double tA = (x2 - x0).dot(edge) / edgeLengthSquared;
  const double tB = (x3 - x0).dot(edge) / edgeLengthSquared;
  geometry.angleGradient.segment<3>(0) = -(1.0 - tA) * gradient2 - (1.0 - tB) * gradient3;
  geometry.angleGradient.segment<3>(3) = -tA * gradient2 - tB * gradient3;
  geometry.angleGradient.segment<3>(6) = gradient2;
  geometry.angleGradient.segment<3>(9) = gradient3;
  geometry.valid = true;
  return geometry;
}

}  // namespace

double bendAngle(const Vector12& positions) {
  return stencilGeometry(positions).angle;
}

BendResponse BendEnergy::evaluate(const Vector12& positions, const Vector12& velocities,
                                  double energyScale, double restAngle) const {
  BendResponse response;
  const StencilGeometry geometry = stencilGeometry(positions);
  if (!geometry.valid) {
    return response;
  }
  const double condition = geometry.angle - restAngle;
  const double conditionRate = geometry.angleGradient.dot(velocities);
  response.angle = geometry.angle;
  response.angleGradient = geometry.angleGradient;
  response.energy = 0.5 * energyScale * stiffness * condition * condition;
  response.forceMagnitude =
      energyScale * (stiffness * condition + dampingCoefficient * conditionRate);
  response.force = -response.forceMagnitude * geometry.angleGradient;
  response.stiffnessScale = energyScale * stiffness;
  response.dampingScale = energyScale * dampingCoefficient;
  return response;
}

}  // namespace largesteps::cloth
