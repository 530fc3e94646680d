#pragma once
// A cloth's particles as the leaves of a btDbvt (Bullet's dynamic AABB tree), built once per
// cloth and refitted to each query's positions: the leaves become the particles' points and
// every internal box is re-merged from its children, children before parents, in one linear
// pass (the tree's shape is never changed, so a refit costs O(n) and is deterministic). Cloth
// neighbours stay neighbours as it deforms, so the shape built from the first pose stays good.
// Private to largesteps_cloth_bullet.

#include <BulletCollision/BroadphaseCollision/btDbvt.h>
#include <btBulletCollisionCommon.h>

#include <array>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"

namespace largesteps::bullet::detail {

class ParticleTree {
 public:
  // A tree over `positions` (3n); with `asset` it also knows the cloth's edges and which edges
  // meet at each particle (asset == nullptr: particles only).
  ParticleTree(const cloth::ClothAsset* asset, const cloth::Vector& positions);
  ParticleTree(const ParticleTree&) = delete;
  ParticleTree& operator=(const ParticleTree&) = delete;

  // Whether this tree was built for `asset` (same object, same particles and edges).
  bool builtFor(const cloth::ClothAsset& asset) const;
  const cloth::ClothAsset* asset() const { return asset_; }
  cloth::Index particleCount() const { return static_cast<cloth::Index>(leaves_.size()); }

  void refit(const cloth::Vector& positions);
  // Box of all particles at the last refit (float, as Bullet stores it).
  const btDbvtVolume& bounds() const { return tree_.m_root->volume; }
  // Appends the particles inside `box` at the last refit, in the tree's (fixed) order.
  void query(const btDbvtVolume& box, std::vector<cloth::Index>& particles);

  const std::vector<std::array<cloth::Index, 2>>& edges() const { return edges_; }
  // Indices into edges() of the edges that have `particle` as an end.
  const cloth::Index* edgesBegin(cloth::Index particle) const {
    return incidentEdges_.data() + incidentStart_[particle];
  }
  const cloth::Index* edgesEnd(cloth::Index particle) const {
    return incidentEdges_.data() + incidentStart_[particle + 1];
  }

  // The asset's triangle `t` (its three particles), and the indices of the triangles with
  // `particle` as a corner.
  const std::array<cloth::Index, 3>& triangle(cloth::Index t) const {
    return asset_->triangles()[static_cast<std::size_t>(t)].particles;
  }
  const cloth::Index* trianglesBegin(cloth::Index particle) const {
    return incidentTriangles_.data() + triangleStart_[particle];
  }
  const cloth::Index* trianglesEnd(cloth::Index particle) const {
    return incidentTriangles_.data() + triangleStart_[particle + 1];
  }

  unsigned long long lastUse = 0;  // for the owner's least-recently-used cache

 private:
  btDbvt tree_;
  std::vector<btDbvtNode*> leaves_;         // leaf of particle i at i
  std::vector<btDbvtNode*> internalNodes_;  // children before parents
  std::vector<const btDbvtNode*> stack_;
  const cloth::ClothAsset* asset_ = nullptr;
  std::vector<std::array<cloth::Index, 2>> edges_;
  const std::array<cloth::Index, 2>* assetEdges_ = nullptr;  // the asset's own array
  std::vector<cloth::Index> incidentStart_;                  // particles + 1
  std::vector<cloth::Index> incidentEdges_;
  std::vector<cloth::Index> triangleStart_;  // particles + 1
  std::vector<cloth::Index> incidentTriangles_;
};

}  // namespace largesteps::bullet::detail
