#pragma once
// The hierarchy of a cloth's own triangles for cloth-cloth contact (cloth::TriangleHierarchy)
// over an FCL BVHModel of axis-aligned boxes. The tree is built once, from the asset's rest
// positions, and refitted (never rebuilt) by FCL on every query; the pairs come from this
// library's own traversal of FCL's nodes. FCL's headers stay in the source file, so users of
// this header need only Eigen.

#include <memory>
#include <utility>
#include <vector>

#include "largesteps/cloth/collider.h"

namespace largesteps::fcl_backend {

class FclTriangleHierarchy final : public cloth::TriangleHierarchy {
 public:
  // Builds the tree over the asset's triangles at its rest positions. The asset is not kept:
  // the hierarchy copies the triangles' particles.
  explicit FclTriangleHierarchy(const cloth::ClothAsset& asset);
  ~FclTriangleHierarchy() override;
  FclTriangleHierarchy(FclTriangleHierarchy&&) noexcept;
  FclTriangleHierarchy& operator=(FclTriangleHierarchy&&) noexcept;
  FclTriangleHierarchy(const FclTriangleHierarchy&) = delete;
  FclTriangleHierarchy& operator=(const FclTriangleHierarchy&) = delete;

  // Replaces `pairs` with every pair (a < b) of triangles sharing no particle whose boxes,
  // each grown by `margin` (m, >= 0) on every side, overlap or touch: two boxes pair when
  // their gap along every axis is at most 2 x margin. Sorted ascending. `positions` is 3n for
  // the asset's n particles; throws std::invalid_argument when it is not or margin < 0.
  // Allocates nothing once `pairs` and the traversal's stack have grown to the largest result.
  void proximityPairs(const cloth::Vector& positions, double margin,
                      std::vector<std::pair<cloth::Index, cloth::Index>>& pairs) override;

  // The same with each triangle's box enclosing its corners at both `start` and `end`.
  void sweptPairs(const cloth::Vector& start, const cloth::Vector& end, double margin,
                  std::vector<std::pair<cloth::Index, cloth::Index>>& pairs) override;

  cloth::Index triangleCount() const;
  // Nodes of FCL's tree: 2 x triangles - 1.
  int nodeCount() const;

 private:
  struct Implementation;
  std::unique_ptr<Implementation> implementation_;
};

}  // namespace largesteps::fcl_backend
