#include "largesteps/cloth/self_contact.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "largesteps/cloth/continuous_collision.h"
#include "largesteps/cloth/proximity.h"

namespace largesteps::cloth {
namespace {

// Tolerance of the continuous test, m: a pair passing closer than this at a coplanar instant
// counts as crossing (conservative, Bridson, Fedkiw & Anderson 2002, section 4).
constexpr double kCrossingTolerance = 1e-6;
// Below this distance (m) the direction from the closest point to the vertex (or between the
// edges' closest points) is round-off, so a spring takes the plane's normal instead.
constexpr double kSmallestDirectionDistance = 1e-9;
// Pairs closer than this multiple of the thickness in the rest shape touch at rest (neighbours
// across a small triangle, a seam) and are never paired.
constexpr double kRestSeparationFactor = 1.5;

using Box = SelfContact::Box;

void addBox(Box& box, const Box& other) {
  for (int k = 0; k < 3; ++k) {
    box.lower[k] = std::min(box.lower[k], other.lower[k]);
    box.upper[k] = std::max(box.upper[k], other.upper[k]);
  }
}

bool boxesOverlap(const Box& a, const Box& b, double margin) {
  bool result = true;
  for (int k = 0; k < 3; ++k)
    result &= (a.lower[k] <= b.upper[k] + margin) & (b.lower[k] <= a.upper[k] + margin);
  return result;
}

// The box of one particle: its position, or its straight path from `start` to `end`.
Box particleBox(const Vector& start, const Vector* end, Index i) {
  const double* a = start.data() + 3 * static_cast<Eigen::Index>(i);
  Box box{{a[0], a[1], a[2]}, {a[0], a[1], a[2]}};
  if (end != nullptr) {
    const double* b = end->data() + 3 * static_cast<Eigen::Index>(i);
    for (int k = 0; k < 3; ++k) {
      box.lower[k] = std::min(box.lower[k], b[k]);
      box.upper[k] = std::max(box.upper[k], b[k]);
    }
  }
  return box;
}

// The boxes of every particle and of every triangle (the union of its corners').
template <class Topology>
void makeBoxes(const std::vector<Topology>& topology, const Vector& start, const Vector* end,
               std::vector<Box>& particleBoxes, std::vector<Box>& triangleBoxes) {
  const auto particleCount = static_cast<Index>(start.size() / 3);
  particleBoxes.resize(static_cast<std::size_t>(particleCount));
  for (Index i = 0; i < particleCount; ++i)
    particleBoxes[static_cast<std::size_t>(i)] = particleBox(start, end, i);
  triangleBoxes.resize(topology.size());
  for (std::size_t t = 0; t < topology.size(); ++t) {
    const std::array<Index, 3>& corners = topology[t].corners;
    Box box = particleBoxes[static_cast<std::size_t>(corners[0])];
    addBox(box, particleBoxes[static_cast<std::size_t>(corners[1])]);
    addBox(box, particleBoxes[static_cast<std::size_t>(corners[2])]);
    triangleBoxes[t] = box;
  }
}

bool sharesParticle(const std::array<Index, 3>& triangle, Index i) {
  return triangle[0] == i || triangle[1] == i || triangle[2] == i;
}

// Orders edge-edge keys as two 64-bit words: the same order as std::array's, cheaper to sort.
bool edgeEdgeLess(const std::array<Index, 4>& a, const std::array<Index, 4>& b) {
  const auto word = [](Index high, Index low) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(high)) << 32) |
           static_cast<std::uint32_t>(low);
  };
  const std::uint64_t a0 = word(a[0], a[1]), b0 = word(b[0], b[1]);
  if (a0 != b0)
    return a0 < b0;
  return word(a[2], a[3]) < word(b[2], b[3]);
}

bool trianglesShareParticle(const std::array<Index, 3>& a, const std::array<Index, 3>& b) {
  return sharesParticle(b, a[0]) || sharesParticle(b, a[1]) || sharesParticle(b, a[2]);
}

// Edge k of a triangle joins corners kEdgeCorners[k][0] and kEdgeCorners[k][1].
constexpr std::array<std::array<std::size_t, 2>, 3> kEdgeCorners = {{{0, 1}, {1, 2}, {2, 0}}};

// A bit of a 64-bit mask for a particle, by a multiplicative hash (grid neighbours, whose indices
// differ by one or by a row, get unrelated bits).
std::uint64_t particleBit(Index particle) {
  return std::uint64_t{1} << ((static_cast<std::uint32_t>(particle) * 0x9E3779B1U) >> 26);
}

// The vertex-triangle pairs (vertex, triangle index) and edge-edge pairs (e0a < e0b, e1a < e1b,
// first edge before the second) of the candidate triangle pairs whose element boxes overlap
// within `margin` and that `keepVertexTriangle` / `keepEdgeEdge` accept, sorted and without
// repeats. `topology` is SelfContact's per-triangle table.
//
// An element pair lies in several triangle pairs (a vertex in about six triangles, an edge in
// two), so each is tested only in the triangle pair of its owners: the vertex's first triangle,
// the edge's triangle of smaller index. That pair is among the candidates whenever the elements'
// boxes are within `margin` (the candidates hold every pair of triangles sharing no particle
// whose boxes are that close), unless the owners share a particle; then every triangle pair
// around the elements tests it and the sort removes the repeats. The exact tests see each pair in
// its sorted form, so their rounding, and with it the output, does not depend on the candidates'
// order.
template <class Topology, class KeepVertexTriangle, class KeepEdgeEdge>
void collectPairs(const std::vector<Topology>& topology,
                  const std::vector<std::pair<Index, Index>>& hiddenVertexTriangle,
                  const std::vector<std::array<Index, 4>>& hiddenEdgeEdge,
                  const std::vector<std::pair<Index, Index>>& triangles,
                  const std::vector<Box>& particleBoxes, const std::vector<Box>& triangleBoxes,
                  double margin, const KeepVertexTriangle& keepVertexTriangle,
                  const KeepEdgeEdge& keepEdgeEdge,
                  std::vector<std::pair<Index, Index>>& vertexTriangle,
                  std::vector<std::array<Index, 4>>& edgeEdge) {
  vertexTriangle.clear();
  edgeEdge.clear();
  const auto at = [&topology](Index triangle) -> const Topology& {
    return topology[static_cast<std::size_t>(triangle)];
  };
  // Whether the owners `a` and `b` share a particle (so that their own pair is no candidate).
  const auto ownersShare = [&](Index a, Index b) {
    const Topology& ta = at(a);
    const Topology& tb = at(b);
    return (ta.particleMask & tb.particleMask) != 0 &&
           trianglesShareParticle(ta.corners, tb.corners);
  };
  for (const auto& [first, second] : triangles) {
    const std::array<Index, 2> indices = {first, second};
    const std::array<const Topology*, 2> sides = {&at(first), &at(second)};
    const std::array<const Box*, 2> pairBoxes = {&triangleBoxes[static_cast<std::size_t>(first)],
                                                 &triangleBoxes[static_cast<std::size_t>(second)]};
    if (!boxesOverlap(*pairBoxes[0], *pairBoxes[1], margin))
      continue;
    const auto cornerBox = [&](std::size_t side, std::size_t k) -> const Box& {
      return particleBoxes[static_cast<std::size_t>(sides[side]->corners[k])];
    };
    // A hierarchy never pairs triangles that share a particle; other callers may.
    const bool adjacent = (sides[0]->particleMask & sides[1]->particleMask) != 0 &&
                          trianglesShareParticle(sides[0]->corners, sides[1]->corners);
    for (std::size_t side = 0; side < 2; ++side) {
      const std::size_t other = 1 - side;
      const std::array<Index, 3>& otherCorners = sides[other]->corners;
      for (std::size_t k = 0; k < 3; ++k) {
        const Index vertex = sides[side]->corners[k];
        if (adjacent && sharesParticle(otherCorners, vertex))
          continue;
        const Index owner = sides[side]->cornerOwner[k];
        if (owner != indices[side] && !ownersShare(owner, indices[other]))
          continue;
        if (!boxesOverlap(cornerBox(side, k), *pairBoxes[other], margin))
          continue;
        if (keepVertexTriangle(vertex, otherCorners))
          vertexTriangle.emplace_back(vertex, indices[other]);
      }
    }
    for (std::size_t i = 0; i < 3; ++i) {
      const Index a0 = sides[0]->corners[kEdgeCorners[i][0]],
                  a1 = sides[0]->corners[kEdgeCorners[i][1]];
      const Index ownerA = sides[0]->edgeOwner[i];
      Box edgeBoxA = cornerBox(0, kEdgeCorners[i][0]);
      addBox(edgeBoxA, cornerBox(0, kEdgeCorners[i][1]));
      for (std::size_t j = 0; j < 3; ++j) {
        const Index ownerB = sides[1]->edgeOwner[j];
        if ((ownerA != first || ownerB != second) && !ownersShare(ownerA, ownerB))
          continue;
        const Index b0 = sides[1]->corners[kEdgeCorners[j][0]],
                    b1 = sides[1]->corners[kEdgeCorners[j][1]];
        if (adjacent && (a0 == b0 || a0 == b1 || a1 == b0 || a1 == b1))
          continue;
        Box edgeBoxB = cornerBox(1, kEdgeCorners[j][0]);
        addBox(edgeBoxB, cornerBox(1, kEdgeCorners[j][1]));
        if (!boxesOverlap(edgeBoxA, edgeBoxB, margin))
          continue;
        std::array<Index, 2> edgeA = {std::min(a0, a1), std::max(a0, a1)};
        std::array<Index, 2> edgeB = {std::min(b0, b1), std::max(b0, b1)};
        if (edgeB < edgeA)
          std::swap(edgeA, edgeB);
        const std::array<Index, 4> key = {edgeA[0], edgeA[1], edgeB[0], edgeB[1]};
        if (keepEdgeEdge(key))
          edgeEdge.push_back(key);
      }
    }
  }
  // The pairs no candidate can hold (findHiddenPairs).
  const auto boxOf = [&particleBoxes](Index i) -> const Box& {
    return particleBoxes[static_cast<std::size_t>(i)];
  };
  for (const auto& [vertex, triangle] : hiddenVertexTriangle) {
    if (boxesOverlap(boxOf(vertex), triangleBoxes[static_cast<std::size_t>(triangle)], margin) &&
        keepVertexTriangle(vertex, at(triangle).corners))
      vertexTriangle.emplace_back(vertex, triangle);
  }
  for (const std::array<Index, 4>& key : hiddenEdgeEdge) {
    Box first = boxOf(key[0]), second = boxOf(key[2]);
    addBox(first, boxOf(key[1]));
    addBox(second, boxOf(key[3]));
    if (boxesOverlap(first, second, margin) && keepEdgeEdge(key))
      edgeEdge.push_back(key);
  }
  std::sort(vertexTriangle.begin(), vertexTriangle.end());
  vertexTriangle.erase(std::unique(vertexTriangle.begin(), vertexTriangle.end()),
                       vertexTriangle.end());
  std::sort(edgeEdge.begin(), edgeEdge.end(), edgeEdgeLess);
  edgeEdge.erase(std::unique(edgeEdge.begin(), edgeEdge.end()), edgeEdge.end());
}

// The element pairs that share no particle but lie only in triangle pairs that do, so that no
// hierarchy (which never pairs triangles sharing a particle) hands them over: a vertex against a
// triangle that touches every triangle around the vertex, an edge against an edge whose
// triangles all touch the first's. They sit mostly along the mesh's boundary, where elements
// have few triangles (a 64x64 grid has about 800 and 1500 of them); in a tight crease they come
// within the thickness. Sorted, keys as collectPairs makes them. `neighbour` is the triangle
// across each edge k, or -1.
template <class Topology>
void findHiddenPairs(const std::vector<Topology>& topology,
                     const std::vector<std::array<Index, 3>>& neighbour, Index particleCount,
                     std::vector<std::pair<Index, Index>>& vertexTriangle,
                     std::vector<std::array<Index, 4>>& edgeEdge) {
  vertexTriangle.clear();
  edgeEdge.clear();
  // The triangles around each particle, as compressed rows.
  std::vector<Index> offsets(static_cast<std::size_t>(particleCount) + 1, 0);
  for (const Topology& triangle : topology)
    for (Index corner : triangle.corners)
      ++offsets[static_cast<std::size_t>(corner) + 1];
  for (std::size_t i = 1; i < offsets.size(); ++i)
    offsets[i] += offsets[i - 1];
  std::vector<Index> stars(static_cast<std::size_t>(offsets.back()));
  std::vector<Index> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t t = 0; t < topology.size(); ++t)
    for (Index corner : topology[t].corners)
      stars[static_cast<std::size_t>(fill[static_cast<std::size_t>(corner)]++)] =
          static_cast<Index>(t);
  const auto starBegin = [&](Index p) {
    return stars.begin() + offsets[static_cast<std::size_t>(p)];
  };
  const auto starEnd = [&](Index p) {
    return stars.begin() + offsets[static_cast<std::size_t>(p) + 1];
  };
  const auto corners = [&](Index t) -> const std::array<Index, 3>& {
    return topology[static_cast<std::size_t>(t)].corners;
  };
  const auto share = [&](Index a, Index b) {
    return trianglesShareParticle(corners(a), corners(b));
  };

  for (Index vertex = 0; vertex < particleCount; ++vertex) {
    if (starBegin(vertex) == starEnd(vertex))
      continue;
    // A hidden triangle touches the vertex's first triangle, so it is around one of its corners.
    for (Index corner : corners(*starBegin(vertex))) {
      for (auto t = starBegin(corner); t != starEnd(corner); ++t) {
        if (sharesParticle(corners(*t), vertex))
          continue;
        const bool hidden = std::all_of(starBegin(vertex), starEnd(vertex),
                                        [&](Index around) { return share(around, *t); });
        if (hidden)
          vertexTriangle.emplace_back(vertex, *t);
      }
    }
  }
  for (std::size_t a = 0; a < topology.size(); ++a) {
    for (std::size_t i = 0; i < 3; ++i) {
      const auto first = static_cast<Index>(a);
      if (topology[a].edgeOwner[i] != first)
        continue;  // each edge once, from its owner
      const Index a0 = corners(first)[kEdgeCorners[i][0]], a1 = corners(first)[kEdgeCorners[i][1]];
      const std::array<Index, 2> aroundFirst = {first, neighbour[a][i]};
      for (Index corner : corners(first)) {
        for (auto b = starBegin(corner); b != starEnd(corner); ++b) {
          for (std::size_t j = 0; j < 3; ++j) {
            const Index second = *b;
            if (topology[static_cast<std::size_t>(second)].edgeOwner[j] != second)
              continue;
            const Index b0 = corners(second)[kEdgeCorners[j][0]],
                        b1 = corners(second)[kEdgeCorners[j][1]];
            if (a0 == b0 || a0 == b1 || a1 == b0 || a1 == b1)
              continue;
            const std::array<Index, 2> aroundSecond = {
                second, neighbour[static_cast<std::size_t>(second)][j]};
            bool hidden = true;
            for (Index x : aroundFirst)
              for (Index y : aroundSecond)
                if (x >= 0 && y >= 0 && !share(x, y))
                  hidden = false;
            if (!hidden)
              continue;
            std::array<Index, 2> edgeA = {std::min(a0, a1), std::max(a0, a1)};
            std::array<Index, 2> edgeB = {std::min(b0, b1), std::max(b0, b1)};
            if (edgeB < edgeA)
              std::swap(edgeA, edgeB);
            edgeEdge.push_back({edgeA[0], edgeA[1], edgeB[0], edgeB[1]});
          }
        }
      }
    }
  }
  std::sort(vertexTriangle.begin(), vertexTriangle.end());
  vertexTriangle.erase(std::unique(vertexTriangle.begin(), vertexTriangle.end()),
                       vertexTriangle.end());
  std::sort(edgeEdge.begin(), edgeEdge.end(), edgeEdgeLess);
  edgeEdge.erase(std::unique(edgeEdge.begin(), edgeEdge.end()), edgeEdge.end());
}

// Cheap conservative pre-tests of the exact proximity, m: false only when the pair certainly is
// no spring. A vertex farther than `thickness` from the triangle's plane is none. Two edges are no
// edge-edge spring when they are parallel (proximity.cpp then takes the closest points at an end,
// below a squared sine of 1e-12; the test here stops at half that, far above the round-off of
// the determinant), or, far from parallel (where the 2x2 solve is accurate), when their lines
// come closest outside either segment or farther apart than `thickness`.
bool vertexMayBeClose(const Vector3& x, const Vector3& a, const Vector3& b, const Vector3& c,
                      double thickness) {
  const Vector3 normal = (b - a).cross(c - a);
  const double height = normal.dot(x - a);
  return height * height <= (thickness * thickness) * normal.squaredNorm() * (1.0 + 1e-9);
}

bool edgesMayBeClose(const Vector3& p0, const Vector3& p1, const Vector3& q0, const Vector3& q1,
                     double thickness) {
  const Vector3 first = p1 - p0, second = q1 - q0, offset = p0 - q0;
  const double a = first.squaredNorm(), b = first.dot(second), e = second.squaredNorm();
  const double determinant = a * e - b * b;
  if (!(determinant > 0.5e-12 * a * e))
    return false;  // parallel (or a zero-length edge)
  if (!(determinant > 1e-6 * a * e))
    return true;  // nearly parallel: to the exact test
  const double c = first.dot(offset), f = second.dot(offset);
  const double s = (b * f - c * e) / determinant, t = (a * f - b * c) / determinant;
  constexpr double kSlack = 1e-9;  // far above the solve's round-off at this conditioning
  if (s < -kSlack || s > 1.0 + kSlack || t < -kSlack || t > 1.0 + kSlack)
    return false;
  const double reach = thickness + 1e-12;
  return (offset + s * first - t * second).squaredNorm() < reach * reach;
}

// With a closest point at an end of either edge, the vertex-triangle pairs of that end cover the
// contact, so an edge-edge spring needs both closest points strictly inside.
bool isInterior(const SegmentSegmentProximity& near) {
  return near.s > 0.0 && near.s < 1.0 && near.t > 0.0 && near.t < 1.0;
}

bool vertexTriangleTouchesAtRest(const ClothAsset& asset, Index vertex,
                                 const std::array<Index, 3>& triangle, double separation) {
  const ParticleVectors& rest = asset.restPositions();
  const auto at = [&rest](Index i) -> const Vector3& { return rest[static_cast<std::size_t>(i)]; };
  return pointTriangleProximity(at(vertex), at(triangle[0]), at(triangle[1]), at(triangle[2]))
             .distance < separation;
}

bool edgeEdgeTouchesAtRest(const ClothAsset& asset, const std::array<Index, 4>& edges,
                           double separation) {
  const ParticleVectors& rest = asset.restPositions();
  const auto at = [&rest](Index i) -> const Vector3& { return rest[static_cast<std::size_t>(i)]; };
  return segmentSegmentProximity(at(edges[0]), at(edges[1]), at(edges[2]), at(edges[3])).distance <
         separation;
}

// The unit normal `planeNormal` (any length; the triangle's normal or the edges' cross product)
// flipped so that `side` (a signed offset of the first element along it) is not negative.
// Without a plane (a zero-area triangle, parallel edges) `offset`'s direction, then +y.
Vector3 orientedNormal(const Vector3& planeNormal, double side, const Vector3& offset) {
  const double length = planeNormal.norm();
  if (length > 0.0)
    return (side < 0.0 ? -1.0 : 1.0) / length * planeNormal;
  const double offsetLength = offset.norm();
  if (offsetLength > 0.0)
    return offset / offsetLength;
  return Vector3::UnitY();
}

// A close pair's spring normal at `positions`: from the second element's closest point to the
// first's; when they (almost) coincide, the plane's normal on the side where the first element
// was in the reference positions (the side it came from).
Vector3 springNormal(const Vector3& offset, double distance, const Vector3& planeNormal,
                     const Vector3& referencePlaneNormal, const Vector3& referenceOffset) {
  if (distance >= kSmallestDirectionDistance)
    return offset / distance;
  return orientedNormal(planeNormal, referencePlaneNormal.dot(referenceOffset), referenceOffset);
}

// A crossing pair's normal at the step start: the plane's normal on the first element's side;
// when the first element starts in the plane, against its motion relative to the second along
// the normal (it came from the side it is moving away from).
Vector3 crossingNormal(const Vector3& planeNormal, const Vector3& offset,
                       const Vector3& relativeMotion) {
  double side = planeNormal.dot(offset);
  if (side == 0.0)
    side = -planeNormal.dot(relativeMotion);
  return orientedNormal(planeNormal, side, offset.norm() > 0.0 ? offset : Vector3(-relativeMotion));
}

// The damping-only spring a crossing pair gets for the retry of its step, at its start.
ContactSpring dampingSpring(const std::array<Index, 4>& particles,
                            const std::array<double, 4>& weights, const Vector3& normal,
                            const Vector3& offset, double thickness) {
  ContactSpring spring;
  spring.particles = particles;
  spring.weights = weights;
  spring.count = 4;
  spring.normal = normal;
  spring.gap = normal.dot(offset);
  spring.rest = thickness;
  spring.stiff = false;
  return spring;
}

}  // namespace

void SelfContact::updateTopology(const ClothAsset& asset) {
  const std::vector<TriangleConstants>& constants = asset.triangles();
  // A position-weighted sum of the corner indices: it changes with any change of topology (not
  // a defence against chosen collisions, only against being handed a different asset).
  std::uint64_t hash =
      static_cast<std::uint64_t>(asset.particleCount()) * 0x9E3779B97F4A7C15ULL + constants.size();
  std::uint64_t weight = 0xBF58476D1CE4E5B9ULL;
  for (const TriangleConstants& triangle : constants) {
    for (Index corner : triangle.particles) {
      hash += (static_cast<std::uint64_t>(corner) + 1) * weight;
      weight += 0x94D049BB133111EBULL;
    }
  }
  if (hash == topologyHash_ && topology_.size() == constants.size())
    return;
  topologyHash_ = hash;
  topology_.resize(constants.size());
  std::vector<Index> firstTriangle(static_cast<std::size_t>(asset.particleCount()), -1);
  // Every edge of every triangle as (smaller, larger particle, triangle, k), sorted: an interior
  // edge's two triangles are then next to each other.
  std::vector<std::array<Index, 4>> halfEdges;
  halfEdges.reserve(3 * constants.size());
  for (std::size_t t = 0; t < constants.size(); ++t) {
    const std::array<Index, 3>& corners = constants[t].particles;
    const auto index = static_cast<Index>(t);
    TriangleTopology& entry = topology_[t];
    entry.corners = corners;
    entry.edgeOwner = {index, index, index};  // until a neighbour of smaller index is found
    entry.particleMask = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      Index& owner = firstTriangle[static_cast<std::size_t>(corners[k])];
      if (owner < 0)
        owner = index;
      entry.particleMask |= particleBit(corners[k]);
      const Index a = corners[kEdgeCorners[k][0]], b = corners[kEdgeCorners[k][1]];
      halfEdges.push_back({std::min(a, b), std::max(a, b), index, static_cast<Index>(k)});
    }
  }
  for (TriangleTopology& entry : topology_) {
    for (std::size_t k = 0; k < 3; ++k)
      entry.cornerOwner[k] = firstTriangle[static_cast<std::size_t>(entry.corners[k])];
  }
  std::sort(halfEdges.begin(), halfEdges.end());
  std::vector<std::array<Index, 3>> neighbour(constants.size(), {-1, -1, -1});
  for (std::size_t i = 0; i + 1 < halfEdges.size(); ++i) {
    const auto& a = halfEdges[i];
    const auto& b = halfEdges[i + 1];
    if (a[0] != b[0] || a[1] != b[1])
      continue;
    const Index owner = std::min(a[2], b[2]);  // a manifold edge has at most two triangles
    const auto ta = static_cast<std::size_t>(a[2]), tb = static_cast<std::size_t>(b[2]);
    const auto ka = static_cast<std::size_t>(a[3]), kb = static_cast<std::size_t>(b[3]);
    topology_[ta].edgeOwner[ka] = owner;
    topology_[tb].edgeOwner[kb] = owner;
    neighbour[ta][ka] = b[2];
    neighbour[tb][kb] = a[2];
  }
  findHiddenPairs(topology_, neighbour, asset.particleCount(), hiddenVertexTriangle_,
                  hiddenEdgeEdge_);
}

void SelfContact::findSprings(const ClothAsset& asset,
                              const std::vector<std::pair<Index, Index>>& triangles,
                              const Vector& positions, const Vector& sideReference,
                              double thickness, std::vector<ContactSpring>& springs) {
  const auto vertexTriangleClose = [&](Index vertex, const std::array<Index, 3>& triangle) {
    const Vector3 x = particle(positions, vertex), a = particle(positions, triangle[0]),
                  b = particle(positions, triangle[1]), c = particle(positions, triangle[2]);
    return vertexMayBeClose(x, a, b, c, thickness) &&
           pointTriangleProximity(x, a, b, c).distance < thickness;
  };
  const auto edgeEdgeClose = [&](const std::array<Index, 4>& edges) {
    const Vector3 p0 = particle(positions, edges[0]), p1 = particle(positions, edges[1]),
                  q0 = particle(positions, edges[2]), q1 = particle(positions, edges[3]);
    if (!edgesMayBeClose(p0, p1, q0, q1, thickness))
      return false;
    const SegmentSegmentProximity near = segmentSegmentProximity(p0, p1, q0, q1);
    return near.distance < thickness && isInterior(near);
  };
  updateTopology(asset);
  makeBoxes(topology_, positions, nullptr, particleBoxes_, triangleBoxes_);
  collectPairs(topology_, hiddenVertexTriangle_, hiddenEdgeEdge_, triangles, particleBoxes_,
               triangleBoxes_, thickness, vertexTriangleClose, edgeEdgeClose, vertexTriangle_,
               edgeEdge_);
  const double separation = kRestSeparationFactor * thickness;

  for (const auto& [vertex, triangleIndex] : vertexTriangle_) {
    const std::array<Index, 3>& triangle =
        topology_[static_cast<std::size_t>(triangleIndex)].corners;
    const Vector3 x = particle(positions, vertex);
    const Vector3 a = particle(positions, triangle[0]), b = particle(positions, triangle[1]),
                  c = particle(positions, triangle[2]);
    const PointTriangleProximity near = pointTriangleProximity(x, a, b, c);
    if (near.distance >= thickness)
      continue;
    if (vertexTriangleTouchesAtRest(asset, vertex, triangle, separation))
      continue;
    const auto& w = near.barycentric;
    const Vector3 ra = particle(sideReference, triangle[0]),
                  rb = particle(sideReference, triangle[1]),
                  rc = particle(sideReference, triangle[2]);
    const Vector3 referenceOffset =
        Vector3(particle(sideReference, vertex)) - (w[0] * ra + w[1] * rb + w[2] * rc);
    ContactSpring spring;
    spring.particles = {vertex, triangle[0], triangle[1], triangle[2]};
    spring.weights = {1.0, -w[0], -w[1], -w[2]};
    spring.count = 4;
    spring.normal = springNormal(x - near.closest, near.distance, (b - a).cross(c - a),
                                 (rb - ra).cross(rc - ra), referenceOffset);
    spring.gap = near.distance;
    spring.rest = thickness;
    springs.push_back(spring);
  }

  for (const std::array<Index, 4>& edges : edgeEdge_) {
    const Vector3 p0 = particle(positions, edges[0]), p1 = particle(positions, edges[1]),
                  q0 = particle(positions, edges[2]), q1 = particle(positions, edges[3]);
    const SegmentSegmentProximity near = segmentSegmentProximity(p0, p1, q0, q1);
    if (near.distance >= thickness || !isInterior(near))
      continue;
    if (edgeEdgeTouchesAtRest(asset, edges, separation))
      continue;
    const Vector3 r0 = particle(sideReference, edges[0]), r1 = particle(sideReference, edges[1]),
                  r2 = particle(sideReference, edges[2]), r3 = particle(sideReference, edges[3]);
    const Vector3 referenceOffset =
        ((1.0 - near.s) * r0 + near.s * r1) - ((1.0 - near.t) * r2 + near.t * r3);
    ContactSpring spring;
    spring.particles = edges;
    spring.weights = {1.0 - near.s, near.s, -(1.0 - near.t), -near.t};
    spring.count = 4;
    spring.normal =
        springNormal(near.onFirst - near.onSecond, near.distance, (p1 - p0).cross(q1 - q0),
                     (r1 - r0).cross(r3 - r2), referenceOffset);
    spring.gap = near.distance;
    spring.rest = thickness;
    springs.push_back(spring);
  }
}

int SelfContact::findCrossings(const ClothAsset& asset,
                               const std::vector<std::pair<Index, Index>>& triangles,
                               const Vector& start, const Vector& end, double thickness,
                               std::vector<ContactSpring>& crossings) {
  const auto motionOf = [&](const std::array<Index, 4>& particles) {
    LinearMotion motion;
    for (std::size_t k = 0; k < 4; ++k) {
      motion.start[k] = particle(start, particles[k]);
      motion.end[k] = particle(end, particles[k]);
    }
    return motion;
  };
  const auto vertexTriangleCrosses = [&](Index vertex, const std::array<Index, 3>& triangle) {
    return vertexTriangleCrossing(motionOf({vertex, triangle[0], triangle[1], triangle[2]}),
                                  kCrossingTolerance) >= 0.0;
  };
  const auto edgeEdgeCrosses = [&](const std::array<Index, 4>& edges) {
    return edgeEdgeCrossing(motionOf(edges), kCrossingTolerance) >= 0.0;
  };
  updateTopology(asset);
  makeBoxes(topology_, start, &end, particleBoxes_, triangleBoxes_);
  collectPairs(topology_, hiddenVertexTriangle_, hiddenEdgeEdge_, triangles, particleBoxes_,
               triangleBoxes_, kCrossingTolerance, vertexTriangleCrosses, edgeEdgeCrosses,
               vertexTriangle_, edgeEdge_);
  const double separation = kRestSeparationFactor * thickness;
  int count = 0;

  for (const auto& [vertex, triangleIndex] : vertexTriangle_) {
    const std::array<Index, 3>& triangle =
        topology_[static_cast<std::size_t>(triangleIndex)].corners;
    const std::array<Index, 4> particles = {vertex, triangle[0], triangle[1], triangle[2]};
    const LinearMotion motion = motionOf(particles);
    if (vertexTriangleTouchesAtRest(asset, vertex, triangle, separation))
      continue;
    const auto& x = motion.start;
    const PointTriangleProximity near = pointTriangleProximity(x[0], x[1], x[2], x[3]);
    const auto& w = near.barycentric;
    Vector3 relativeMotion = motion.end[0] - x[0];
    for (std::size_t k = 0; k < 3; ++k)
      relativeMotion -= w[k] * (motion.end[k + 1] - x[k + 1]);
    const Vector3 offset = x[0] - near.closest;
    crossings.push_back(dampingSpring(particles, {1.0, -w[0], -w[1], -w[2]},
                                      crossingNormal((x[2] - x[1]).cross(x[3] - x[1]), offset,
                                                     relativeMotion),
                                      offset, thickness));
    ++count;
  }

  for (const std::array<Index, 4>& edges : edgeEdge_) {
    const LinearMotion motion = motionOf(edges);
    if (edgeEdgeTouchesAtRest(asset, edges, separation))
      continue;
    const auto& x = motion.start;
    const SegmentSegmentProximity near = segmentSegmentProximity(x[0], x[1], x[2], x[3]);
    const double s = near.s, t = near.t;
    const std::array<double, 4> weights = {1.0 - s, s, -(1.0 - t), -t};
    Vector3 relativeMotion = Vector3::Zero();
    for (std::size_t k = 0; k < 4; ++k)
      relativeMotion += weights[k] * (motion.end[k] - x[k]);
    const Vector3 offset = near.onFirst - near.onSecond;
    crossings.push_back(dampingSpring(
        edges, weights, crossingNormal((x[1] - x[0]).cross(x[3] - x[2]), offset, relativeMotion),
        offset, thickness));
    ++count;
  }
  return count;
}

}  // namespace largesteps::cloth
