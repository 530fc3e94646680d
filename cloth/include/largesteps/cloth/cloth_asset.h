#pragma once
// The immutable part of a cloth: topology, rest shape, per-element constants and the matrix
// pattern. Built once from a mesh, shared by every instance of the same garment and never
// changed by a step.

#include <array>
#include <memory>
#include <vector>

#include "largesteps/cloth/block_sparse_matrix.h"
#include "largesteps/cloth/triangle_mesh.h"
#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

// Constants of one triangle. With dx1 = x1 - x0, dx2 = x2 - x0 and rest differences
// (du1, dv1), (du2, dv2), D = du1 dv2 - du2 dv1, the paper's (its equation 9)
//   [wu wv] = [dx1 dx2] [[du1 du2], [dv1 dv2]]^-1
// is linear in the corners: wu = sum_k dwu[k] x_k, wv = sum_k dwv[k] x_k, where
//   dwu = ((dv1 - dv2)/D, dv2/D, -dv1/D) and dwv = ((du2 - du1)/D, -du2/D, du1/D).
struct TriangleConstants {
  std::array<Index, 3> particles;
  double restArea;             // m^2
  std::array<double, 3> dwu;   // 1/m
  std::array<double, 3> dwv;   // 1/m
  std::array<Index, 9> slots;  // matrix slot of block (a, b) at a * 3 + b, corners a, b in 0..2
};

// A bending stencil: the interior edge (x0, x1) and the two opposite corners,
//
//          x2
//         /  \        triangle A = (x0, x1, x2)
//       x0 ---- x1    the shared edge
//         \  /        triangle B = (x1, x0, x3)
//          x3
//
// The bend condition is the signed angle between the normals of A and B (zero when flat).
struct BendConstants {
  std::array<Index, 4> particles;  // x0, x1 (the edge), x2, x3 (the opposite corners)
  // Resolution-independent energy scale |e|^2 / (area A + area B) (dimensionless, rest values).
  // With it a grid sheet bent into a cylinder of curvature kappa about a grid axis stores
  // (k/2) kappa^2 per m^2 of rest area at every resolution, so k is the bending modulus in N m
  // along the warp and weft. Bent about a diagonal the same sheet stores about 1.5 times that:
  // an edge-based bending energy is anisotropic on a triangulated grid (tests/assembly_test.cpp
  // measures both). Grinspun et al. 2003 ("Discrete shells") weight theta^2 by |e|^2 over a
  // third of the two areas, three times this scale.
  double energyScale;
  double restAngle;             // rad; zero because the rest shape is the flat (u, v) plane
  std::array<Index, 16> slots;  // matrix slot of block (a, b) at a * 4 + b
  // The quadratic bend condition's K (dimensionless) and w = 1 / (area A + area B) (1/m^2),
  // quadratic_bend_energy.h.
  std::array<double, 4> curvatureWeights;
  double curvatureScale;
};

class ClothAsset {
 public:
  // Builds the asset; throws std::invalid_argument with validateMesh's sentence when the mesh
  // is unusable.
  static std::shared_ptr<const ClothAsset> fromMesh(const TriangleMesh& mesh);

  Index particleCount() const { return particleCount_; }
  const ParticleVectors& restPositions() const { return restPositions_; }  // initial pose, m
  const std::vector<TriangleConstants>& triangles() const { return triangles_; }
  // Rest (u, v) of each triangle corner, m (as given in the mesh).
  const std::vector<std::array<Vector2, 3>>& restCoordinates() const { return restCoordinates_; }
  const std::vector<BendConstants>& bends() const { return bends_; }
  // Every mesh edge once, as (smaller, larger) particle index, sorted: the segments the
  // collision back ends test against obstacles and against each other.
  const std::vector<std::array<Index, 2>>& edges() const { return edges_; }
  // Lumped rest area per particle: a third of the rest area of each adjacent triangle (m^2).
  // Mass is density times this (the paper's section 2.1).
  const std::vector<double>& lumpedAreas() const { return lumpedAreas_; }
  const std::shared_ptr<const BlockSparsityPattern>& pattern() const { return pattern_; }
  // For every slot of the pattern, the slot of its transpose: the assembly adds the elements'
  // blocks on and above the diagonal only and copies the ones below from these.
  const std::vector<Index>& transposeSlots() const { return transposeSlots_; }
  // For every slot of the pattern, sum over the stencils of w K_a K_b (1/m^2): the quadratic
  // bend energy's Hessian is k times this, times the identity, in each block
  // (quadratic_bend_energy.h).
  const std::vector<double>& bendWeights() const { return bendWeights_; }
  double totalRestArea() const;

 private:
  Index particleCount_ = 0;
  ParticleVectors restPositions_;
  std::vector<TriangleConstants> triangles_;
  std::vector<std::array<Vector2, 3>> restCoordinates_;
  std::vector<BendConstants> bends_;
  std::vector<std::array<Index, 2>> edges_;
  std::vector<double> lumpedAreas_;
  std::vector<Index> transposeSlots_;
  std::vector<double> bendWeights_;
  std::shared_ptr<const BlockSparsityPattern> pattern_;
};

}  // namespace largesteps::cloth
