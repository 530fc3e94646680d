#include "largesteps/cloth/force_model.h"

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

ForceModel ForceModel::fromMaterial(const ClothMaterial& material) {
  ForceModel model;
  model.stretch = {material.stretchStiffness,
                   material.stretchDampingRatio * material.stretchStiffness, material.stretchU,
                   material.stretchV};
  model.shear = {material.shearStiffness, material.shearDampingRatio * material.shearStiffness};
  model.bendModel = material.bendModel;
  model.bend = {material.bendStiffness, material.bendDampingRatio * material.bendStiffness};
  model.quadraticBend = {material.bendStiffness,
                         material.bendDampingRatio * material.bendStiffness};
  return model;
}

void ElementBuffers::resize(const ClothAsset& asset) {
  triangles.resize(asset.triangles().size());
  bends.resize(asset.bends().size());
  bendDamping.resize(asset.bends().size());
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

// The block updates read everything before they write, so that the compiler needs no check of
// whether the target overlaps the operands, and vectorises them. Blocks are 9 row-major doubles.

// target += block.
void addBlock(double* target, const double* block) {
  double sum[9];
  for (int k = 0; k < 9; ++k) sum[k] = target[k] + block[k];
  for (int k = 0; k < 9; ++k) target[k] = sum[k];
}

// target -= first + second: a block of corner 0 from two of corners 1 and 2 (cornerZeroBlocks,
// membrane_element.h).
void subtractSum(double* target, const double* first, const double* second) {
  double sum[9];
  for (int k = 0; k < 9; ++k) sum[k] = target[k] - (first[k] + second[k]);
  for (int k = 0; k < 9; ++k) target[k] = sum[k];
}

// target += (b11 + b22) + (b12 + b21): block (0, 0) of a triangle.
void addCornerZero(double* target, const TriangleContribution& contribution) {
  const double* b11 = contribution.block11.data();
  const double* b12 = contribution.block12.data();
  const double* b21 = contribution.block21.data();
  const double* b22 = contribution.block22.data();
  double sum[9];
  for (int k = 0; k < 9; ++k) sum[k] = target[k] + ((b11[k] + b22[k]) + (b12[k] + b21[k]));
  for (int k = 0; k < 9; ++k) target[k] = sum[k];
}

// target += block^T.
void addTransposedBlock(double* target, const double* block) {
  double sum[9];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) sum[3 * i + j] = target[3 * i + j] + block[3 * j + i];
  }
  for (int k = 0; k < 9; ++k) target[k] = sum[k];
}

// The rows one thread of assembleSystem writes.
struct RowRange {
  Index first, end;
  bool owns(Index row) const { return row >= first && row < end; }
};

// One triangle's contribution to the owned rows of b and, when `values` is not null, to the
// owned blocks of A on and above the diagonal (the ones below are copied from these afterwards,
// mirrorLowerBlocks): of a pair of corners, the block in the row of the smaller particle index.
void addTriangle(const TriangleConstants& triangle, const TriangleContribution& contribution,
                 const RowRange& rows, double* values, Vector& rightHandSide) {
  const auto& corners = triangle.particles;
  const bool own0 = rows.owns(corners[0]), own1 = rows.owns(corners[1]),
             own2 = rows.owns(corners[2]);
  if (!own0 && !own1 && !own2) return;
  // A triangle's corner forces sum to zero (membrane_element.h).
  if (own0) {
    particle(rightHandSide, corners[0]) -=
        contribution.rightHandSide[0] + contribution.rightHandSide[1];
  }
  if (own1) particle(rightHandSide, corners[1]) += contribution.rightHandSide[0];
  if (own2) particle(rightHandSide, corners[2]) += contribution.rightHandSide[1];
  if (values == nullptr) return;
  // Corner 0's blocks by the zero sums, as cornerZeroBlocks (membrane_element.h) has them; of
  // each pair the one above the diagonal, which is the other's transpose to the last bit.
  const double* b11 = contribution.block11.data();
  const double* b12 = contribution.block12.data();
  const double* b21 = contribution.block21.data();
  const double* b22 = contribution.block22.data();
  const auto& slots = triangle.slots;
  if (own0) addCornerZero(values + 9 * slots[0], contribution);
  if (own1) addBlock(values + 9 * slots[4], b11);
  if (own2) addBlock(values + 9 * slots[8], b22);
  if (corners[0] < corners[1]) {
    if (own0) subtractSum(values + 9 * slots[1], b11, b21);
  } else if (own1) {
    subtractSum(values + 9 * slots[3], b11, b12);
  }
  if (corners[0] < corners[2]) {
    if (own0) subtractSum(values + 9 * slots[2], b12, b22);
  } else if (own2) {
    subtractSum(values + 9 * slots[6], b21, b22);
  }
  if (corners[1] < corners[2]) {
    if (own1) addBlock(values + 9 * slots[5], b12);
  } else if (own2) {
    addBlock(values + 9 * slots[7], b21);
  }
}

// One bending stencil's contribution: b_e = -rightHandSide g, A_e = matrixScale g g^T.
void addBend(const BendConstants& bend, const BendContribution& contribution, const RowRange& rows,
             double* values, Vector& rightHandSide) {
  const auto& corners = bend.particles;
  const bool own[4] = {rows.owns(corners[0]), rows.owns(corners[1]), rows.owns(corners[2]),
                       rows.owns(corners[3])};
  if (!own[0] && !own[1] && !own[2] && !own[3]) return;
  const auto& gradient = contribution.angleGradient;
  for (int a = 0; a < 4; ++a) {
    if (own[a]) particle(rightHandSide, corners[a]) -= contribution.rightHandSide * gradient[a];
  }
  if (values == nullptr) return;
  // Block (a, b) = (scale g_a) g_b^T, computed once for a < b; the diagonal blocks mirror
  // their upper triangle.
  const double scale = contribution.matrixScale;
  const Vector3 scaled[4] = {scale * gradient[0], scale * gradient[1], scale * gradient[2],
                             scale * gradient[3]};
  const auto diagonal = [&](int a) {
    if (!own[a]) return;
    const double* s = scaled[a].data();
    const double* g = gradient[a].data();
    const double upper01 = s[0] * g[1], upper02 = s[0] * g[2], upper12 = s[1] * g[2];
    const double block[9] = {s[0] * g[0], upper01, upper02, upper01,    s[1] * g[1],
                             upper12,     upper02, upper12, s[2] * g[2]};
    addBlock(values + 9 * bend.slots[a * 4 + a], block);
  };
  // Of a pair, only the block above the diagonal (in the row of the smaller particle index).
  const auto pair = [&](int a, int b) {
    const bool upper = corners[a] < corners[b];
    if (!own[upper ? a : b]) return;
    const double* s = scaled[a].data();
    const double* g = gradient[b].data();
    const double block[9] = {s[0] * g[0], s[0] * g[1], s[0] * g[2], s[1] * g[0], s[1] * g[1],
                             s[1] * g[2], s[2] * g[0], s[2] * g[1], s[2] * g[2]};
    if (upper)
      addBlock(values + 9 * bend.slots[a * 4 + b], block);
    else
      addTransposedBlock(values + 9 * bend.slots[b * 4 + a], block);
  };
  diagonal(0), diagonal(1), diagonal(2), diagonal(3);
  pair(0, 1), pair(0, 2), pair(0, 3), pair(1, 2), pair(1, 3), pair(2, 3);
}

// Copies into every block below the diagonal of the owned rows the transpose of its partner
// above, which the elements filled: the sums the lower blocks would have gathered are the same
// numbers transposed, added in the same element order, so A is what adding both halves gave,
// to the last bit, for a third fewer block updates.
void mirrorLowerBlocks(const BlockSparsityPattern& pattern, const std::vector<Index>& transposes,
                       const RowRange& rows, double* values) {
  for (Index row = rows.first; row < rows.end; ++row) {
    for (Index slot = pattern.rowStart[row]; slot < pattern.diagonalSlot[row]; ++slot) {
      const double* upper = values + 9 * transposes[static_cast<std::size_t>(slot)];
      double* lower = values + 9 * slot;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) lower[3 * i + j] = upper[3 * j + i];
      }
    }
  }
}

// The quadratic bend energy's part of the owned rows: b_i -= sum_j c_ij u_j and, when `values`
// is not null, scale c_ij added to the diagonal of block (i, j) on and above the diagonal, with
// c the constant weights of ClothAsset::bendWeights and u = ElementBuffers::bendLoad.
void addQuadraticBend(const BlockSparsityPattern& pattern, const std::vector<double>& weights,
                      const Vector& load, double scale, const RowRange& rows, double* values,
                      Vector& rightHandSide) {
  for (Index row = rows.first; row < rows.end; ++row) {
    Vector3 sum = Vector3::Zero();
    for (Index slot = pattern.rowStart[row]; slot < pattern.rowStart[row + 1]; ++slot) {
      const double weight = weights[static_cast<std::size_t>(slot)];
      sum += weight * particle(load, pattern.columns[slot]);
      // The blocks below the diagonal are copied from their transposes afterwards.
      if (values != nullptr && slot >= pattern.diagonalSlot[row]) {
        double* block = values + 9 * slot;
        const double diagonal = scale * weight;
        block[0] += diagonal;
        block[4] += diagonal;
        block[8] += diagonal;
      }
    }
    particle(rightHandSide, row) -= sum;
  }
}

}  // namespace

void evaluateElements(const ClothAsset& asset, const ForceModel& model, const Vector& positions,
                      const Vector& velocities, const Vector& correction,
                      const SystemCoefficients& coefficients, ElementBuffers& buffers,
                      int threads) {
  // Each element writes only its own buffer entries, so any split over threads is exact.
  const auto& triangles = asset.triangles();
  parallelFor(threads, static_cast<Index>(triangles.size()), [&](Index begin, Index end) {
    evaluateMembraneElements(model.stretch, model.shear, model.hessianMode, triangles, begin, end,
                             positions, velocities, correction, coefficients, buffers.triangles);
  });
  if (model.bendModel == BendModel::Quadratic) {
    // The stencils' Hessian is constant: what changes is only the vector it multiplies into b
    // (quadratic_bend_energy.h), and the scale of its blocks in A.
    const QuadraticBendEnergy& bend = model.quadraticBend;
    buffers.bendLoad = (coefficients.forceScale * bend.stiffness) * positions;
    if (coefficients.correctionScale != 0.0)
      buffers.bendLoad += (coefficients.correctionScale * bend.stiffness) * correction;
    buffers.bendMatrixScale = coefficients.dampingScale * bend.dampingCoefficient +
                              coefficients.stiffnessScale * bend.stiffness;
    const auto& stencils = asset.bends();
    parallelFor(threads, static_cast<Index>(stencils.size()), [&](Index begin, Index end) {
      for (Index e = begin; e < end; ++e) {
        const BendConstants& stencil = stencils[e];
        Vector3 condition = Vector3::Zero(), rate = Vector3::Zero();
        for (int corner = 0; corner < 4; ++corner) {
          const double weight = stencil.curvatureWeights[corner];
          condition += weight * particle(positions, stencil.particles[corner]);
          rate += weight * particle(velocities, stencil.particles[corner]);
        }
        buffers.bendDamping[e] =
            coefficients.forceScale *
            quadraticBendDamping(condition, rate,
                                 bend.dampingCoefficient * stencil.curvatureScale);
      }
    });
    return;
  }
  buffers.bendLoad.resize(0);
  const auto& bends = asset.bends();
  parallelFor(threads, static_cast<Index>(bends.size()), [&](Index begin, Index end) {
    evaluateBendElements(model.bend, bends, begin, end, positions, velocities, correction,
                         coefficients, buffers.bends);
  });
}

void assembleSystem(const ClothAsset& asset, const ElementBuffers& buffers,
                    const SystemCoefficients& coefficients, const std::vector<double>& masses,
                    const Vector& externalForce, BlockSparseMatrix* matrix, Vector& rightHandSide,
                    int threads) {
  const Index n = asset.particleCount();
  rightHandSide = coefficients.forceScale * externalForce;
  double* values = nullptr;
  if (matrix != nullptr) {
    matrix->setZero();
    for (Index i = 0; i < n; ++i) {
      matrix->block(matrix->pattern().diagonalSlot[i])
          .diagonal()
          .setConstant(coefficients.massScale * masses[i]);
    }
    values = matrix->values();
  }

  // Each thread owns a range of rows (particles) and adds, in ascending element order, the
  // contributions of every element to its own rows only: no two threads write the same block or
  // entry of b, and every sum is taken in element order, the same for any thread count. Only
  // blocks on and above the diagonal are added; those below are their transposes, copied
  // after, so A is symmetric to the last bit.
  const auto& triangles = asset.triangles();
  const auto& bends = asset.bends();
  const bool quadraticBend = buffers.bendLoad.size() == rightHandSide.size();
  parallelRanges(threads, n, [&](Index firstRow, Index endRow) {
    const RowRange rows{firstRow, endRow};
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      addTriangle(triangles[t], buffers.triangles[t], rows, values, rightHandSide);
    }
    if (quadraticBend) {
      addQuadraticBend(*asset.pattern(), asset.bendWeights(), buffers.bendLoad,
                       buffers.bendMatrixScale, rows, values, rightHandSide);
      for (std::size_t e = 0; e < bends.size(); ++e) {
        for (int corner = 0; corner < 4; ++corner) {
          const Index p = bends[e].particles[corner];
          if (rows.owns(p))
            particle(rightHandSide, p) += bends[e].curvatureWeights[corner] * buffers.bendDamping[e];
        }
      }
    } else {
      for (std::size_t e = 0; e < bends.size(); ++e) {
        addBend(bends[e], buffers.bends[e], rows, values, rightHandSide);
      }
    }
  });
  if (values == nullptr) return;
  // Every upper block is complete before any row copies from it.
  parallelRanges(threads, n, [&](Index firstRow, Index endRow) {
    mirrorLowerBlocks(*asset.pattern(), asset.transposeSlots(), RowRange{firstRow, endRow},
                      values);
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
    if (model.bendModel == BendModel::Quadratic) {
      energy += model.quadraticBend
                    .evaluate(gatherStencil(bend, positions), gatherStencil(bend, still),
                              bend.curvatureWeights, bend.curvatureScale)
                    .energy;
      continue;
    }
    energy += model.bend
                  .evaluate(gatherStencil(bend, positions), gatherStencil(bend, still),
                            bend.energyScale, bend.restAngle)
                  .energy;
  }
  return energy;
}

}  // namespace largesteps::cloth
