#include "largesteps/cloth_fcl/fcl_triangle_hierarchy.h"

// FCL 0.7's BVH_model-inl.h calls fit() from fcl/math/bv/utility.h without including it.
#include <fcl/geometry/bvh/BVH_internal.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/AABB.h>
#include <fcl/math/bv/utility.h>
#include <fcl/math/triangle.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace largesteps::fcl_backend {

using cloth::Index;
using cloth::Vector;

namespace {

using Box = fcl::AABB<double>;

// One node of FCL's tree, copied once at construction. FCL 0.7 compiles BVNodeBase's accessors
// (isLeaf, leftChild, rightChild, primitiveId) into libfcl, so each would be an out-of-line
// call per visited node, and a refit never changes the tree's shape, so the traversal reads
// these copies and takes only the boxes from FCL.
struct NodeLinks {
  int left = -1;  // children, -1 at a leaf
  int right = -1;
  Index triangle = -1;  // the leaf's triangle, -1 inside the tree
};

// Both boxes grown by `margin` on every side, written exactly so (rather than one box grown by
// twice the margin) to keep a leaf's test the same arithmetic as a brute-force test of the
// specification. The test is monotone in the box bounds, so a parent, whose box is the exact
// union of its children's, passes whenever one of its leaf pairs does. A NaN bound fails.
bool grownBoxesOverlap(const Box& a, const Box& b, double margin) {
  // Non-short-circuit: whether boxes overlap is close to a coin toss deep in the tree, so one
  // branch on the six comparisons costs less than six mispredictable ones.
  bool overlap = true;
  for (int axis = 0; axis < 3; ++axis) {
    overlap &= a.min_[axis] - margin <= b.max_[axis] + margin;
    overlap &= b.min_[axis] - margin <= a.max_[axis] + margin;
  }
  return overlap;
}

// Which of two inner nodes to open: the larger, so the boxes compared next are of like size.
double boxSize(const Box& box) {
  return (box.max_ - box.min_).sum();
}

bool shareParticle(const std::array<Index, 3>& a, const std::array<Index, 3>& b) {
  for (const Index particleA : a) {
    for (const Index particleB : b) {
      if (particleA == particleB)
        return true;
    }
  }
  return false;
}

void requireOk(int status, const char* call) {
  if (status != fcl::BVH_OK) {
    throw std::runtime_error(std::string("FclTriangleHierarchy: FCL's ") + call +
                             " returned error " + std::to_string(status));
  }
}

}  // namespace

struct FclTriangleHierarchy::Implementation {
  fcl::BVHModel<Box> model;
  std::vector<NodeLinks> nodes;
  std::vector<std::array<Index, 3>> corners;  // particles of each triangle
  Index particleCount = 0;
  // Pending (node, node) tasks of the traversal; a node paired with itself stands for the pairs
  // of triangles both inside it. Kept so that a query allocates nothing once it has grown.
  std::vector<std::pair<int, int>> stack;
  // Scratch of sortPairs: the pairs sorted by their second triangle, and per triangle the next
  // free slot of its run (one entry more than there are triangles, for the counting).
  std::vector<std::pair<Index, Index>> sorted;
  std::vector<std::size_t> nextSlot;

  void requirePositions(const Vector& positions, const char* name) const {
    if (positions.size() != 3 * static_cast<Eigen::Index>(particleCount)) {
      throw std::invalid_argument("FclTriangleHierarchy: " + std::string(name) + " has " +
                                  std::to_string(positions.size()) + " entries, expected 3 x " +
                                  std::to_string(particleCount) + " particles");
    }
  }

  // Refits FCL's boxes so each leaf encloses its triangle at `start` and at `end`.
  void refit(const Vector& start, const Vector& end) {
    requireOk(model.beginUpdateModel(), "beginUpdateModel");
    // FCL's bottom-up refit fits each leaf around its triangle's corners in both prev_vertices
    // and vertices whenever prev_vertices exists, and it exists from the first update on:
    // beginUpdateModel moves the last frame there. Left alone, every query's boxes would be
    // swept from wherever the previous query was, so the earlier frame is set here: `start`,
    // which is `end` itself for the boxes of one pose.
    for (Index i = 0; i < particleCount; ++i) {
      model.prev_vertices[i] = cloth::particle(start, i);
      requireOk(model.updateVertex(cloth::particle(end, i)), "updateVertex");
    }
    requireOk(model.endUpdateModel(/*refit=*/true, /*bottomup=*/true), "endUpdateModel");
  }

  // Every pair of leaves whose grown boxes overlap, by a simultaneous descent of the tree
  // against itself. A pair of nodes is tested before it is pushed, so the stack holds only
  // overlapping pairs, and a pair of leaves is reported at once.
  void collect(double margin, std::vector<std::pair<Index, Index>>& pairs) {
    pairs.clear();
    stack.clear();
    if (nodes[0].triangle < 0)
      stack.emplace_back(0, 0);  // a one-triangle tree has no pairs
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      const NodeLinks& linksA = nodes[a];
      if (a == b) {
        // Inner by construction: a self task is pushed for inner nodes only.
        for (const int child : {linksA.left, linksA.right}) {
          if (nodes[child].triangle < 0)
            stack.emplace_back(child, child);
        }
        visit(linksA.left, linksA.right, margin, pairs);
        continue;
      }
      const NodeLinks& linksB = nodes[b];
      const bool openA =
          linksB.triangle >= 0 ||
          (linksA.triangle < 0 && boxSize(model.getBV(a).bv) >= boxSize(model.getBV(b).bv));
      if (openA) {
        visit(linksA.left, b, margin, pairs);
        visit(linksA.right, b, margin, pairs);
      } else {
        visit(a, linksB.left, margin, pairs);
        visit(a, linksB.right, margin, pairs);
      }
    }
    sortPairs(pairs);
  }

  // Tests two distinct nodes: reports a pair of leaves, pushes a pair with an inner node.
  void visit(int a, int b, double margin, std::vector<std::pair<Index, Index>>& pairs) {
    if (!grownBoxesOverlap(model.getBV(a).bv, model.getBV(b).bv, margin))
      return;
    const Index triangleA = nodes[a].triangle;
    const Index triangleB = nodes[b].triangle;
    if (triangleA < 0 || triangleB < 0) {
      stack.emplace_back(a, b);
    } else if (!shareParticle(corners[triangleA], corners[triangleB])) {
      pairs.emplace_back(std::min(triangleA, triangleB), std::max(triangleA, triangleB));
    }
  }

  // Ascending order in O(pairs + triangles), a radix sort whose digits are triangle indices:
  // stably by the second triangle, then stably by the first. One comparison sort of all pairs
  // cost about a fifth of a query.
  void sortPairs(std::vector<std::pair<Index, Index>>& pairs) {
    sorted.resize(pairs.size());
    sortByTriangle(pairs, sorted, &std::pair<Index, Index>::second);
    sortByTriangle(sorted, pairs, &std::pair<Index, Index>::first);
  }

  // A stable counting sort of `from` into `to` (the same size) on one triangle of each pair.
  void sortByTriangle(const std::vector<std::pair<Index, Index>>& from,
                      std::vector<std::pair<Index, Index>>& to,
                      Index std::pair<Index, Index>::*triangle) {
    std::fill(nextSlot.begin(), nextSlot.end(), 0);
    for (const auto& pair : from)
      ++nextSlot[static_cast<std::size_t>(pair.*triangle) + 1];
    for (std::size_t t = 1; t < nextSlot.size(); ++t)
      nextSlot[t] += nextSlot[t - 1];
    for (const auto& pair : from)
      to[nextSlot[static_cast<std::size_t>(pair.*triangle)]++] = pair;
  }
};

FclTriangleHierarchy::FclTriangleHierarchy(const cloth::ClothAsset& asset)
    : implementation_(std::make_unique<Implementation>()) {
  Implementation& hierarchy = *implementation_;
  const std::vector<cloth::TriangleConstants>& triangles = asset.triangles();
  if (triangles.empty()) {
    throw std::invalid_argument("FclTriangleHierarchy: the asset has no triangles");
  }
  hierarchy.particleCount = asset.particleCount();

  const cloth::ParticleVectors& rest = asset.restPositions();
  const std::vector<fcl::Vector3<double>> vertices(rest.begin(), rest.end());
  std::vector<fcl::Triangle> faces;
  faces.reserve(triangles.size());
  hierarchy.corners.reserve(triangles.size());
  for (const cloth::TriangleConstants& triangle : triangles) {
    const std::array<Index, 3>& p = triangle.particles;
    faces.emplace_back(static_cast<std::size_t>(p[0]), static_cast<std::size_t>(p[1]),
                       static_cast<std::size_t>(p[2]));
    hierarchy.corners.push_back(p);
  }
  // addSubModel shares the vertices between triangles (addTriangle would copy three per
  // triangle), so that a refit takes one updateVertex per particle.
  fcl::BVHModel<Box>& model = hierarchy.model;
  requireOk(model.beginModel(static_cast<int>(faces.size()), static_cast<int>(vertices.size())),
            "beginModel");
  requireOk(model.addSubModel(vertices, faces), "addSubModel");
  requireOk(model.endModel(), "endModel");

  // FCL allocates its previous-frame array on the first update; one here keeps that out of the
  // first query.
  Vector restVector(3 * static_cast<Eigen::Index>(hierarchy.particleCount));
  for (Index i = 0; i < hierarchy.particleCount; ++i)
    cloth::particle(restVector, i) = rest[i];
  hierarchy.refit(restVector, restVector);

  const int nodeTotal = model.getNumBVs();
  hierarchy.nodes.resize(static_cast<std::size_t>(nodeTotal));
  // FCL numbers a node's children after the node, so one forward pass gives every depth.
  std::vector<int> depths(static_cast<std::size_t>(nodeTotal), 0);
  int deepest = 0;
  for (int node = 0; node < nodeTotal; ++node) {
    const fcl::BVNode<Box>& fclNode = model.getBV(node);
    NodeLinks& links = hierarchy.nodes[static_cast<std::size_t>(node)];
    const int depth = depths[static_cast<std::size_t>(node)];
    deepest = std::max(deepest, depth);
    if (fclNode.isLeaf()) {
      links.triangle = static_cast<Index>(fclNode.primitiveId());
    } else {
      links.left = fclNode.leftChild();
      links.right = fclNode.rightChild();
      depths[static_cast<std::size_t>(links.left)] = depth + 1;
      depths[static_cast<std::size_t>(links.right)] = depth + 1;
    }
  }
  // Each step of the descent opens one node of a pair, so a path of the traversal is at most
  // twice the tree's depth long, and each step leaves at most two tasks behind on the stack.
  hierarchy.stack.reserve(static_cast<std::size_t>(4 * deepest + 8));
  hierarchy.nextSlot.resize(triangles.size() + 1);
}

FclTriangleHierarchy::~FclTriangleHierarchy() = default;
FclTriangleHierarchy::FclTriangleHierarchy(FclTriangleHierarchy&&) noexcept = default;
FclTriangleHierarchy& FclTriangleHierarchy::operator=(FclTriangleHierarchy&&) noexcept = default;

void FclTriangleHierarchy::proximityPairs(const Vector& positions, double margin,
                                          std::vector<std::pair<Index, Index>>& pairs) {
  if (!(margin >= 0.0))
    throw std::invalid_argument("FclTriangleHierarchy: margin must be >= 0");
  implementation_->requirePositions(positions, "positions");
  implementation_->refit(positions, positions);
  implementation_->collect(margin, pairs);
}

void FclTriangleHierarchy::sweptPairs(const Vector& start, const Vector& end, double margin,
                                      std::vector<std::pair<Index, Index>>& pairs) {
  if (!(margin >= 0.0))
    throw std::invalid_argument("FclTriangleHierarchy: margin must be >= 0");
  implementation_->requirePositions(start, "start");
  implementation_->requirePositions(end, "end");
  implementation_->refit(start, end);
  implementation_->collect(margin, pairs);
}

Index FclTriangleHierarchy::triangleCount() const {
  return static_cast<Index>(implementation_->corners.size());
}

int FclTriangleHierarchy::nodeCount() const {
  return implementation_->model.getNumBVs();
}

}  // namespace largesteps::fcl_backend
