#pragma once
// The narrow phase of cloth-cloth contact (the paper's section 6.2 with Bridson et al.'s
// continuous test): from candidate triangle pairs (a TriangleHierarchy's output), the
// vertex-triangle and edge-edge pairs that are within the thickness (proximity springs) or that
// cross during a step (the step is rejected). Elements sharing a particle are never paired,
// and neither are pairs closer than 1.5 thickness in the asset's rest positions (they touch at
// rest). Each vertex-triangle and edge-edge pair is reported once, in a fixed order (the
// vertex-triangle springs by vertex then triangle index, then the edge-edge springs by their
// particles), whatever the order of the candidates and however often they repeat.
//
// The candidates must hold every pair of triangles sharing no particle whose boxes (swept from
// `start` to `end` for findCrossings) are within `thickness` of each other (1e-6 m for
// findCrossings), as TriangleHierarchy::proximityPairs(positions, thickness / 2) and
// sweptPairs(start, end, 1e-6) give; extra pairs, pairs sharing a particle and either order of
// a pair are harmless (so the pairs of sweptPairs(start, end, thickness / 2) serve findSprings
// at `end` too, which is how the contact stage saves a query after each accepted step). Each
// element pair is tested only in the candidate pair of the triangles that own its elements (so
// a pair is tested once, not once per triangle around it); element pairs that only lie in
// triangle pairs sharing a particle (along the mesh's boundary, in a tight crease) are found
// from the asset's topology, not from the candidates.
//
// Both calls append to the output list. The first call with an asset builds the per-asset tables
// (it allocates); later calls with the same asset allocate only when the lists outgrow their
// capacity.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/contact.h"

namespace largesteps::cloth {

class SelfContact {
 public:
  // An axis-aligned box, m: of a particle's position or straight path, or of a triangle's.
  // Plain doubles, the inner loop over every candidate reads them.
  struct Box {
    double lower[3], upper[3];
  };

  // Builds the per-asset tables now (both calls build them if the asset changed): O(triangles)
  // with a star's size squared, so a cloth pays it at construction rather than in a frame.
  void prepare(const ClothAsset& asset) { updateTopology(asset); }

  // Appends springs (stiff, rest = thickness) for every pair within `thickness` (m) at
  // `positions`: vertex-triangle pairs with weights (1, -b0, -b1, -b2) from the closest point's
  // barycentric coordinates, and edge-edge pairs whose closest points are inside both edges
  // (otherwise a vertex-triangle pair of an end covers the contact) with weights
  // (1 - s, s, -(1 - t), -t). The normal points from the triangle (or second edge) to the vertex
  // (or first edge); when the pair is closer than 1e-9 m it is the triangle's normal (or the
  // edges' cross product) on the side the pair was on in `sideReference` (the previous accepted
  // positions). The gap is the distance.
  void findSprings(const ClothAsset& asset, const std::vector<std::pair<Index, Index>>& triangles,
                   const Vector& positions, const Vector& sideReference, double thickness,
                   std::vector<ContactSpring>& springs);

  // Appends the pairs that touch during the motion from `start` to `end` (continuous test,
  // tolerance 1e-6 m), whether or not they were within `thickness` at the start. Each is
  // returned as a damping-only spring (stiff = false, rest = thickness) for the retry of the
  // rejected step, with its weights at `start` and its normal there: the triangle's normal (or
  // the edges' cross product) turned toward the side the vertex (or first edge) was on, so that
  // the gap, sum w_k n . x_k, is the first element's height above the other's plane. Returns the
  // number appended.
  int findCrossings(const ClothAsset& asset, const std::vector<std::pair<Index, Index>>& triangles,
                    const Vector& start, const Vector& end, double thickness,
                    std::vector<ContactSpring>& crossings);

 private:
  // Per triangle, from the asset's topology, so that each element pair is tested in one
  // triangle pair only (self_contact.cpp, collectPairs): its particles, the owner of each
  // corner (the particle's first triangle) and of each edge k, corners k and k + 1 (the
  // triangle of smaller index across it), and a 64-bit hash of its particles (two triangles
  // whose masks do not meet share no particle).
  struct TriangleTopology {
    std::array<Index, 3> corners;
    std::array<Index, 3> cornerOwner;
    std::array<Index, 3> edgeOwner;
    std::uint64_t particleMask;
  };
  // Rebuilds topology_ when the asset's triangles change (checked by a hash, O(triangles)).
  void updateTopology(const ClothAsset& asset);

  // Scratch, kept so a step allocates nothing once the contact count is stable. The boxes of
  // every particle and triangle, made once per call, not once per candidate pair (a particle
  // lies in about 30 of them on a flat sheet).
  std::vector<Box> particleBoxes_, triangleBoxes_;
  std::vector<std::pair<Index, Index>> vertexTriangle_;
  std::vector<std::array<Index, 4>> edgeEdge_;
  std::uint64_t topologyHash_ = 0;
  std::vector<TriangleTopology> topology_;
  // Per asset: the element pairs no candidate can hold, because every triangle pair around them
  // shares a particle (tested on every call, besides the candidates' pairs).
  std::vector<std::pair<Index, Index>> hiddenVertexTriangle_;
  std::vector<std::array<Index, 4>> hiddenEdgeEdge_;
};

}  // namespace largesteps::cloth
