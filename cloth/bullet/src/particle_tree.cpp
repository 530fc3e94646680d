#include "particle_tree.h"

#include <algorithm>
#include <stdexcept>

namespace largesteps::bullet::detail {
namespace {

btDbvtVolume pointBox(const cloth::Vector& positions, cloth::Index particle) {
  const btVector3 point(static_cast<btScalar>(positions[3 * particle]),
                        static_cast<btScalar>(positions[3 * particle + 1]),
                        static_cast<btScalar>(positions[3 * particle + 2]));
  return btDbvtVolume::FromMM(point, point);
}

}  // namespace

ParticleTree::ParticleTree(const cloth::ClothAsset* asset, const cloth::Vector& positions)
    : asset_(asset) {
  const auto count = static_cast<cloth::Index>(positions.size() / 3);
  if (count == 0) {
    throw std::invalid_argument("a cloth needs at least one particle");
  }
  leaves_.resize(static_cast<std::size_t>(count));
  for (cloth::Index particle = 0; particle < count; ++particle) {
    btDbvtNode* leaf = tree_.insert(pointBox(positions, particle), nullptr);
    leaf->dataAsInt = particle;
    leaves_[static_cast<std::size_t>(particle)] = leaf;
  }
  // Top-down rebuild for a balanced tree; it keeps the leaf nodes and replaces the others.
  // Bullet's default finishes groups of up to 128 leaves bottom-up, which is cubic in the group
  // size (0.2 s for 4096 particles); splitting all the way down takes a few milliseconds.
  tree_.optimizeTopDown(2);

  // Internal nodes in reversed pre-order: every node comes after all of its descendants.
  std::vector<btDbvtNode*> pending{tree_.m_root};
  while (!pending.empty()) {
    btDbvtNode* node = pending.back();
    pending.pop_back();
    if (node->isleaf()) {
      continue;
    }
    internalNodes_.push_back(node);
    pending.push_back(node->childs[0]);
    pending.push_back(node->childs[1]);
  }
  std::reverse(internalNodes_.begin(), internalNodes_.end());
  stack_.reserve(64);

  if (asset == nullptr) {
    return;
  }
  edges_ = asset->edges();
  assetEdges_ = asset->edges().data();
  incidentStart_.assign(static_cast<std::size_t>(count) + 1, 0);
  for (const auto& edge : edges_) {
    ++incidentStart_[static_cast<std::size_t>(edge[0]) + 1];
    ++incidentStart_[static_cast<std::size_t>(edge[1]) + 1];
  }
  for (std::size_t i = 1; i < incidentStart_.size(); ++i) {
    incidentStart_[i] += incidentStart_[i - 1];
  }
  incidentEdges_.resize(2 * edges_.size());
  std::vector<cloth::Index> fill(incidentStart_.begin(), incidentStart_.end() - 1);
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    for (const cloth::Index end : edges_[e]) {
      incidentEdges_[static_cast<std::size_t>(fill[static_cast<std::size_t>(end)]++)] =
          static_cast<cloth::Index>(e);
    }
  }
  const auto& triangles = asset->triangles();
  triangleStart_.assign(static_cast<std::size_t>(count) + 1, 0);
  for (const auto& triangle : triangles) {
    for (const cloth::Index corner : triangle.particles)
      ++triangleStart_[static_cast<std::size_t>(corner) + 1];
  }
  for (std::size_t i = 1; i < triangleStart_.size(); ++i)
    triangleStart_[i] += triangleStart_[i - 1];
  incidentTriangles_.resize(3 * triangles.size());
  fill.assign(triangleStart_.begin(), triangleStart_.end() - 1);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (const cloth::Index corner : triangles[t].particles)
      incidentTriangles_[static_cast<std::size_t>(fill[static_cast<std::size_t>(corner)]++)] =
          static_cast<cloth::Index>(t);
  }
}

bool ParticleTree::builtFor(const cloth::ClothAsset& asset) const {
  // An asset never changes, so the same object with the same edge list is the same cloth. (A
  // new asset at a freed one's address that also got its edge array's address, count and end
  // edges would pass; the tree holds its own copy of the edges, so that could only change
  // which edges are tested, never reach outside the arrays.)
  const auto& edges = asset.edges();
  return asset_ == &asset && particleCount() == asset.particleCount() &&
         edges.size() == edges_.size() && edges.data() == assetEdges_ &&
         (edges.empty() || (edges.front() == edges_.front() && edges.back() == edges_.back()));
}

void ParticleTree::refit(const cloth::Vector& positions) {
  if (positions.size() != 3 * static_cast<Eigen::Index>(leaves_.size())) {
    throw std::invalid_argument("positions must hold 3 entries per particle of the cloth");
  }
  for (std::size_t particle = 0; particle < leaves_.size(); ++particle) {
    leaves_[particle]->volume = pointBox(positions, static_cast<cloth::Index>(particle));
  }
  for (btDbvtNode* node : internalNodes_) {
    Merge(node->childs[0]->volume, node->childs[1]->volume, node->volume);
  }
}

void ParticleTree::query(const btDbvtVolume& box, std::vector<cloth::Index>& particles) {
  stack_.clear();
  stack_.push_back(tree_.m_root);
  while (!stack_.empty()) {
    const btDbvtNode* node = stack_.back();
    stack_.pop_back();
    if (!Intersect(node->volume, box)) {
      continue;
    }
    if (node->isleaf()) {
      particles.push_back(node->dataAsInt);
    } else {
      stack_.push_back(node->childs[1]);
      stack_.push_back(node->childs[0]);
    }
  }
}

}  // namespace largesteps::bullet::detail
