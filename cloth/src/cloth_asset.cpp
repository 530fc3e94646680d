#include "largesteps/cloth/cloth_asset.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "largesteps/cloth/quadratic_bend_energy.h"

namespace largesteps::cloth {
namespace {

TriangleConstants triangleConstants(const std::array<Index, 3>& particles,
                                    const std::array<Vector2, 3>& rest) {
  const double du1 = rest[1].x() - rest[0].x(), dv1 = rest[1].y() - rest[0].y();
  const double du2 = rest[2].x() - rest[0].x(), dv2 = rest[2].y() - rest[0].y();
  const double determinant = du1 * dv2 - du2 * dv1;
  TriangleConstants constants{};
  constants.particles = particles;
  constants.restArea = 0.5 * std::abs(determinant);
  constants.dwu = {(dv1 - dv2) / determinant, dv2 / determinant, -dv1 / determinant};
  constants.dwv = {(du2 - du1) / determinant, -du2 / determinant, du1 / determinant};
  return constants;
}

}  // namespace

std::shared_ptr<const ClothAsset> ClothAsset::fromMesh(const TriangleMesh& mesh) {
  if (std::string problem = validateMesh(mesh); !problem.empty()) {
    throw std::invalid_argument("cloth mesh: " + problem);
  }
  auto asset = std::make_shared<ClothAsset>();
  asset->particleCount_ = static_cast<Index>(mesh.positions.size());
  asset->restPositions_ = mesh.positions;
  asset->restCoordinates_ = mesh.restCoordinates;
  asset->lumpedAreas_.assign(asset->particleCount_, 0.0);

  // Interior edges: the first triangle to use an edge opens a stencil, the second closes it.
  struct OpenEdge {
    Index triangle;
    Index opposite;
  };
  std::map<std::pair<Index, Index>, OpenEdge> openEdges;
  std::vector<std::pair<Index, Index>> couplings;

  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& particles = mesh.triangles[t];
    TriangleConstants constants = triangleConstants(particles, mesh.restCoordinates[t]);
    for (Index corner : particles)
      asset->lumpedAreas_[corner] += constants.restArea / 3.0;
    asset->triangles_.push_back(constants);
    for (int corner = 0; corner < 3; ++corner) {
      const Index a = particles[corner], b = particles[(corner + 1) % 3];
      const Index opposite = particles[(corner + 2) % 3];
      couplings.emplace_back(a, b);
      const auto key = std::minmax(a, b);
      asset->edges_.push_back({key.first, key.second});
      const auto found = openEdges.find(key);
      if (found == openEdges.end()) {
        openEdges.emplace(key, OpenEdge{static_cast<Index>(t), opposite});
        continue;
      }
      BendConstants bend{};
      // x0, x1 follow the first triangle's winding so that x2 = its opposite corner.
      const auto& first = mesh.triangles[found->second.triangle];
      Index x0 = a, x1 = b;
      for (int c = 0; c < 3; ++c) {
        if (first[c] != found->second.opposite)
          continue;
        x0 = first[(c + 1) % 3];
        x1 = first[(c + 2) % 3];
      }
      bend.particles = {x0, x1, found->second.opposite, opposite};
      const double edgeLength =
          (mesh.restCoordinates[t][corner] - mesh.restCoordinates[t][(corner + 1) % 3]).norm();
      const double areas = asset->triangles_[found->second.triangle].restArea + constants.restArea;
      bend.energyScale = edgeLength * edgeLength / areas;
      bend.restAngle = 0.0;
      // Each wing's corners in its own triangle's rest plane.
      const auto restOf = [&](std::size_t triangle, Index p) {
        for (int c = 0; c < 3; ++c) {
          if (mesh.triangles[triangle][c] == p)
            return mesh.restCoordinates[triangle][c];
        }
        return Vector2(0.0, 0.0);  // not reached: p is a corner of the triangle
      };
      const auto wingA = static_cast<std::size_t>(found->second.triangle);
      bend.curvatureWeights = quadraticBendWeights(
          {restOf(wingA, x0), restOf(wingA, x1), restOf(wingA, bend.particles[2])},
          {restOf(t, x0), restOf(t, x1), restOf(t, opposite)});
      bend.curvatureScale = 1.0 / areas;
      asset->bends_.push_back(bend);
      couplings.emplace_back(found->second.opposite, opposite);
      openEdges.erase(found);
    }
  }

  std::sort(asset->edges_.begin(), asset->edges_.end());
  asset->edges_.erase(std::unique(asset->edges_.begin(), asset->edges_.end()), asset->edges_.end());

  asset->pattern_ = std::make_shared<const BlockSparsityPattern>(
      BlockSparsityPattern::fromPairs(asset->particleCount_, couplings));
  const BlockSparsityPattern& pattern = *asset->pattern_;
  asset->transposeSlots_.resize(static_cast<std::size_t>(pattern.slotCount()));
  for (Index row = 0; row < pattern.rows; ++row) {
    for (Index slot = pattern.rowStart[row]; slot < pattern.rowStart[row + 1]; ++slot)
      asset->transposeSlots_[static_cast<std::size_t>(slot)] =
          pattern.findSlot(pattern.columns[slot], row);
  }
  for (TriangleConstants& triangle : asset->triangles_) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        triangle.slots[a * 3 + b] = pattern.findSlot(triangle.particles[a], triangle.particles[b]);
  }
  asset->bendWeights_.assign(static_cast<std::size_t>(pattern.slotCount()), 0.0);
  for (BendConstants& bend : asset->bends_) {
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        bend.slots[a * 4 + b] = pattern.findSlot(bend.particles[a], bend.particles[b]);
        // K_a K_b first: the same bits for (a, b) and (b, a), so the weights are symmetric.
        asset->bendWeights_[static_cast<std::size_t>(bend.slots[a * 4 + b])] +=
            bend.curvatureScale * (bend.curvatureWeights[a] * bend.curvatureWeights[b]);
      }
    }
  }
  return asset;
}

double ClothAsset::totalRestArea() const {
  return std::accumulate(lumpedAreas_.begin(), lumpedAreas_.end(), 0.0);
}

}  // namespace largesteps::cloth
