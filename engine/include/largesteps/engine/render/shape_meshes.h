#pragma once
// Triangle meshes to draw: the rigid bodies' shapes in their own frames, and smooth normals of a
// cloth from its current positions.

#include <array>
#include <vector>

#include "largesteps/cloth/types.h"
#include "largesteps/engine/physics_world.h"

namespace largesteps::engine::render {

// Positions (m) and unit normals per vertex; triangles counter-clockwise seen from outside.
struct ShapeMesh {
  std::vector<cloth::Vector3> positions;
  std::vector<cloth::Vector3> normals;
  std::vector<std::array<cloth::Index, 3>> triangles;
};

// Half the side of the square a plane is drawn as, centred on the plane's point nearest the
// body's origin, m.
inline constexpr double kPlaneHalfSize = 25.0;

// The shape in the body's frame. Boxes and triangle meshes are flat shaded (each face its own
// vertices); spheres and capsules are smooth, with `segments` divisions round the equator
// (at least 8) and half as many from pole to pole. A capsule lies along local y, as Bullet's.
ShapeMesh shapeMesh(const ShapeDescription& shape, int segments = 32);

// Area-weighted vertex normals of a triangle mesh given as (3n) flat positions: each vertex's
// normal is the normalised sum of the (unnormalised) cross products of its triangles, so large
// triangles count in proportion to their area. A vertex whose sum vanishes gets +y.
std::vector<cloth::Vector3> smoothNormals(
    const cloth::Vector& positions, const std::vector<std::array<cloth::Index, 3>>& triangles);

}  // namespace largesteps::engine::render
