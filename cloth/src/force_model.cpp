#include "largesteps/cloth/force_model.h"

#include "largesteps/cloth/parallel.h"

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
                      const SystemCoefficients& coefficients, ElementBuffers& buffers,
                      int threads) {
  const auto& triangles = asset.triangles();
  const bool correct = coefficients.correctionScale != 0.0;
  // Each element writes only its own buffer entries, so any split over threads is exact.
  parallelFor(threads, static_cast<Index>(triangles.size()), [&](Index begin, Index end) {
    for (Index t = begin; t < end; ++t) {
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
  });

  const auto& bends = asset.bends();
  parallelFor(threads, static_cast<Index>(bends.size()), [&](Index begin, Index end) {
    for (Index e = begin; e < end; ++e) {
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
  });
}

void assembleSystem(const ClothAsset& asset, const ElementBuffers& buffers,
                    const SystemCoefficients& coefficients, const std::vector<double>& masses,
                    const Vector& externalForce, BlockSparseMatrix* matrix, Vector& rightHandSide,
                    int threads) {
  const Index n = asset.particleCount();
  rightHandSide = coefficients.forceScale * externalForce;
  if (matrix != nullptr) {
    matrix->setZero();
    for (Index i = 0; i < n; ++i) {
      matrix->block(matrix->pattern().diagonalSlot[i]).diagonal().setConstant(
          coefficients.massScale * masses[i]);
    }
  }

  // Each thread owns a range of rows (particles) and adds, in ascending element order, the
  // contributions of every element to its own rows only: no two threads write the same block or
  // entry of b, and every sum is taken in element order, the same for any thread count.
  const auto& triangles = asset.triangles();
  const auto& bends = asset.bends();
  parallelRanges(threads, n, [&](Index firstRow, Index endRow) {
    const auto owned = [&](Index particleIndex) {
      return particleIndex >= firstRow && particleIndex < endRow;
    };
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      const TriangleConstants& triangle = triangles[t];
      if (!owned(triangle.particles[0]) && !owned(triangle.particles[1]) &&
          !owned(triangle.particles[2])) {
        continue;
      }
      const Vector6& stress = buffers.triangleRightHandSide[t];
      const Matrix6& element = buffers.triangleMatrix[t];
      const Matrix3 uu = element.block<3, 3>(0, 0), uv = element.block<3, 3>(0, 3),
                    vu = element.block<3, 3>(3, 0), vv = element.block<3, 3>(3, 3);
      for (int a = 0; a < 3; ++a) {
        if (!owned(triangle.particles[a])) continue;
        particle(rightHandSide, triangle.particles[a]) -=
            triangle.dwu[a] * stress.head<3>() + triangle.dwv[a] * stress.tail<3>();
        if (matrix == nullptr) continue;
        // Block (a, b) of G^T K_F G, with dF/dx_a = (dwu_a I; dwv_a I).
        for (int b = 0; b < 3; ++b) {
          matrix->block(triangle.slots[a * 3 + b]) +=
              (triangle.dwu[a] * triangle.dwu[b]) * uu + (triangle.dwu[a] * triangle.dwv[b]) * uv +
              (triangle.dwv[a] * triangle.dwu[b]) * vu + (triangle.dwv[a] * triangle.dwv[b]) * vv;
        }
      }
    }
    for (std::size_t e = 0; e < bends.size(); ++e) {
      const BendConstants& bend = bends[e];
      if (!owned(bend.particles[0]) && !owned(bend.particles[1]) && !owned(bend.particles[2]) &&
          !owned(bend.particles[3])) {
        continue;
      }
      const Vector12& gradient = buffers.bendGradient[e];
      const double scale = buffers.bendMatrix[e];
      for (int a = 0; a < 4; ++a) {
        if (!owned(bend.particles[a])) continue;
        particle(rightHandSide, bend.particles[a]) -=
            buffers.bendRightHandSide[e] * gradient.segment<3>(3 * a);
        if (matrix == nullptr) continue;
        for (int b = 0; b < 4; ++b) {
          matrix->block(bend.slots[a * 4 + b]) +=
              scale * gradient.segment<3>(3 * a) * gradient.segment<3>(3 * b).transpose();
        }
      }
    }
  });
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
