#include "largesteps/cloth/force_model.h"

namespace largesteps::cloth {

ForceModel ForceModel::fromMaterial(const ClothMaterial& material) {
  ForceModel model;
  model.stretch = {material.stretchStiffness,
                   material.stretchDampingRatio * material.stretchStiffness, material.stretchU,
                   material.stretchV};
  model.shear = {material.shearStiffness, material.shearDampingRatio * material.shearStiffness};
  model.bend = {material.bendStiffness, material.bendDampingRatio * material.bendStiffness};
  return model;
}

void ElementBuffers::resize(const ClothAsset& asset) {
  triangleRightHandSide.resize(asset.triangles().size());
  triangleMatrix.resize(asset.triangles().size());
  bendGradient.resize(asset.bends().size());
  bendRightHandSide.resize(asset.bends().size());
  bendMatrix.resize(asset.bends().size());
}

std::pair<Vector3, Vector3> deformationGradient(const TriangleConstants& triangle,
                                                const Vector& positions) {
  Vector3 wu = Vector3::Zero(), wv = Vector3::Zero();
  for (int corner = 0; corner < 3; ++corner) {
    const auto x = particle(positions, triangle.particles[corner]);
    wu += triangle.dwu[corner] * x;
    wv += triangle.dwv[corner] * x;
  }
  return {wu, wv};
}

TriangleDeformation triangleDeformation(const TriangleConstants& triangle, const Vector& positions,
                                        const Vector& velocities) {
  // F is linear in the corners, so its rate is the same map applied to the velocities.
  const auto [wu, wv] = deformationGradient(triangle, positions);
  const auto [wuRate, wvRate] = deformationGradient(triangle, velocities);
  return {wu, wv, wuRate, wvRate};
}

namespace {

Vector12 gatherStencil(const BendConstants& bend, const Vector& vector) {
  Vector12 stacked;
  for (int corner = 0; corner < 4; ++corner) {
    stacked.segment<3>(3 * corner) = particle(vector, bend.particles[corner]);
  }
  return stacked;
}

}  // namespace

void evaluateElements(const ClothAsset& asset, const ForceModel& model, const Vector& positions,
                      const Vector& velocities, const Vector& correction,
                      const SystemCoefficients& coefficients, ElementBuffers& buffers) {
  const auto& triangles = asset.triangles();
  const bool correct = coefficients.correctionScale != 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const TriangleConstants& triangle = triangles[t];
    const TriangleDeformation deformation = triangleDeformation(triangle, positions, velocities);
    MembraneResponse response =
        model.stretch.evaluate(deformation, triangle.restArea, model.hessianMode);
    response += model.shear.evaluate(deformation, triangle.restArea, model.hessianMode);
    Vector6 rightHandSide =
        coefficients.forceScale * (response.elasticStress + response.dampingStress);
    if (correct) {
      // K w = G^T K_F (G w): map w to F-space once instead of forming the 9x9 element matrix.
      Vector6 correctionF = Vector6::Zero();
      for (int corner = 0; corner < 3; ++corner) {
        const auto w = particle(correction, triangle.particles[corner]);
        correctionF.head<3>() += triangle.dwu[corner] * w;
        correctionF.tail<3>() += triangle.dwv[corner] * w;
      }
      rightHandSide += coefficients.correctionScale * (response.stiffness * correctionF);
    }
    buffers.triangleRightHandSide[t] = rightHandSide;
    buffers.triangleMatrix[t] = coefficients.dampingScale * response.damping +
                                coefficients.stiffnessScale * response.stiffness;
  }

  const auto& bends = asset.bends();
  for (std::size_t e = 0; e < bends.size(); ++e) {
    const BendConstants& bend = bends[e];
    const BendResponse response =
        model.bend.evaluate(gatherStencil(bend, positions), gatherStencil(bend, velocities),
                            bend.energyScale, bend.restAngle);
    // force = -forceMagnitude g, so b_e = -(forceScale forceMagnitude + correction) g.
    double rightHandSide = coefficients.forceScale * response.forceMagnitude;
    if (correct) {
      rightHandSide += coefficients.correctionScale * response.stiffnessScale *
                       response.angleGradient.dot(gatherStencil(bend, correction));
    }
    buffers.bendGradient[e] = response.angleGradient;
    buffers.bendRightHandSide[e] = rightHandSide;
    buffers.bendMatrix[e] = coefficients.dampingScale * response.dampingScale +
                            coefficients.stiffnessScale * response.stiffnessScale;
  }
}

void assembleSystem(const ClothAsset& asset, const ElementBuffers& buffers,
                    const SystemCoefficients& coefficients, const std::vector<double>& masses,
                    const Vector& externalForce, BlockSparseMatrix* matrix, Vector& rightHandSide) {
  const Index n = asset.particleCount();
  rightHandSide = coefficients.forceScale * externalForce;
  if (matrix != nullptr) {
    matrix->setZero();
    for (Index i = 0; i < n; ++i) {
      matrix->block(matrix->pattern().diagonalSlot[i])
          .diagonal()
          .setConstant(coefficients.massScale * masses[i]);
    }
  }

  const auto& triangles = asset.triangles();
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const TriangleConstants& triangle = triangles[t];
    const Vector6& stress = buffers.triangleRightHandSide[t];
    for (int a = 0; a < 3; ++a) {
      particle(rightHandSide, triangle.particles[a]) -=
          triangle.dwu[a] * stress.head<3>() + triangle.dwv[a] * stress.tail<3>();
    }
    if (matrix == nullptr)
      continue;
    const Matrix6& element = buffers.triangleMatrix[t];
    const Matrix3 uu = element.block<3, 3>(0, 0), uv = element.block<3, 3>(0, 3),
                  vu = element.block<3, 3>(3, 0), vv = element.block<3, 3>(3, 3);
    // Block (a, b) of G^T K_F G, with dF/dx_a = (dwu_a I; dwv_a I).
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        matrix->block(triangle.slots[a * 3 + b]) +=
            (triangle.dwu[a] * triangle.dwu[b]) * uu + (triangle.dwu[a] * triangle.dwv[b]) * uv +
            (triangle.dwv[a] * triangle.dwu[b]) * vu + (triangle.dwv[a] * triangle.dwv[b]) * vv;
      }
    }
  }

  const auto& bends = asset.bends();
  for (std::size_t e = 0; e < bends.size(); ++e) {
    const BendConstants& bend = bends[e];
    const Vector12& gradient = buffers.bendGradient[e];
    for (int a = 0; a < 4; ++a) {
      particle(rightHandSide, bend.particles[a]) -=
          buffers.bendRightHandSide[e] * gradient.segment<3>(3 * a);
    }
    if (matrix == nullptr)
      continue;
    const double scale = buffers.bendMatrix[e];
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        matrix->block(bend.slots[a * 4 + b]) +=
            scale * gradient.segment<3>(3 * a) * gradient.segment<3>(3 * b).transpose();
      }
    }
  }
}

double internalEnergy(const ClothAsset& asset, const ForceModel& model, const Vector& positions) {
  const Vector still = Vector::Zero(positions.size());
  double energy = 0.0;
  for (const TriangleConstants& triangle : asset.triangles()) {
    const TriangleDeformation deformation = triangleDeformation(triangle, positions, still);
    energy += model.stretch.evaluate(deformation, triangle.restArea, HessianMode::Exact).energy;
    energy += model.shear.evaluate(deformation, triangle.restArea, HessianMode::Exact).energy;
  }
  for (const BendConstants& bend : asset.bends()) {
    energy += model.bend
                  .evaluate(gatherStencil(bend, positions), gatherStencil(bend, still),
                            bend.energyScale, bend.restAngle)
                  .energy;
  }
  return energy;
}

}  // namespace largesteps::cloth
