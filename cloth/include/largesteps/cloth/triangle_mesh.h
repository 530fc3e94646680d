#pragma once
// A triangle mesh as a user hands it to the solver: 3-D positions (the initial pose), a planar
// rest coordinate (u, v) per triangle corner (so seams may carry several), and the triangles.

#include <array>
#include <string>
#include <vector>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

struct TriangleMesh {
  ParticleVectors positions;                    // (particles) initial positions, m
  std::vector<std::array<Index, 3>> triangles;  // (triangles) particle indices, counter-clockwise
  // (triangles x 3) rest coordinates in metres of the flat cloth; u is the warp direction,
  // v the weft. The cloth is at rest where its triangles have exactly these shapes.
  std::vector<std::array<Vector2, 3>> restCoordinates;
};

// Checks a mesh before an asset is built from it; returns an empty string when the mesh is fine,
// otherwise a sentence naming the first problem (index out of range, degenerate rest triangle,
// an edge shared by more than two triangles, a particle in no triangle, non-finite values,
// sizes that disagree).
std::string validateMesh(const TriangleMesh& mesh);

// A rectangular sheet of resolution x resolution particles spanning width x height metres in the
// (u, v) plane, triangulated with alternating diagonals so the mesh has no preferred shear
// direction. Particle (i, j) (i along u, j along v) has index j * resolution + i. The initial
// pose places u along +x and v along `vAxis` starting at `origin`.
TriangleMesh makeGridSheet(int resolution, double width, double height, const Vector3& origin,
                           const Vector3& vAxis);

}  // namespace largesteps::cloth
