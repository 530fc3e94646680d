#include "largesteps/engine/render/shape_meshes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace largesteps::engine::render {

using cloth::Index;
using cloth::Vector3;

namespace {

Index addVertex(ShapeMesh& mesh, const Vector3& position, const Vector3& normal) {
  mesh.positions.push_back(position);
  mesh.normals.push_back(normal);
  return static_cast<Index>(mesh.positions.size() - 1);
}

// Adds the triangle counter-clockwise about its vertices' normals (swapping two corners when
// its winding disagrees with them); drops a triangle of zero area (the poles of a sphere).
void addTriangle(ShapeMesh& mesh, Index a, Index b, Index c) {
  const Vector3 cross =
      (mesh.positions[b] - mesh.positions[a]).cross(mesh.positions[c] - mesh.positions[a]);
  if (cross.squaredNorm() == 0.0)
    return;
  const Vector3 normalSum = mesh.normals[a] + mesh.normals[b] + mesh.normals[c];
  if (cross.dot(normalSum) < 0.0)
    std::swap(b, c);
  mesh.triangles.push_back({a, b, c});
}

// A flat rectangle centred on `centre` with half sides along `halfU` and `halfV`, facing
// halfU x halfV.
void addRectangle(ShapeMesh& mesh, const Vector3& centre, const Vector3& halfU,
                  const Vector3& halfV) {
  const Vector3 normal = halfU.cross(halfV).normalized();
  const Index first = addVertex(mesh, centre - halfU - halfV, normal);
  addVertex(mesh, centre + halfU - halfV, normal);
  addVertex(mesh, centre + halfU + halfV, normal);
  addVertex(mesh, centre - halfU + halfV, normal);
  addTriangle(mesh, first, first + 1, first + 2);
  addTriangle(mesh, first, first + 2, first + 3);
}

ShapeMesh boxMesh(const Vector3& halfExtents) {
  ShapeMesh mesh;
  for (int axis = 0; axis < 3; ++axis) {
    // Cyclic axes: e_axis = e_next x e_after, so the rectangle faces +axis; swapped for -axis.
    const Vector3 next = Vector3::Unit((axis + 1) % 3) * halfExtents[(axis + 1) % 3];
    const Vector3 after = Vector3::Unit((axis + 2) % 3) * halfExtents[(axis + 2) % 3];
    const Vector3 centre = Vector3::Unit(axis) * halfExtents[axis];
    addRectangle(mesh, centre, next, after);
    addRectangle(mesh, -centre, after, next);
  }
  return mesh;
}

// A sphere of `radius`, or a capsule when halfHeight > 0: the upper hemisphere lifted by
// halfHeight along y and the lower one lowered by as much, the band between them the cylinder.
// Rings run from the north pole (polar angle 0) to the south pole (pi).
ShapeMesh roundMesh(double radius, double halfHeight, int segments) {
  segments = std::max(segments, 8);
  const int slices = segments;
  // About half as many rings from pole to pole, an even count so that one lies on the equator.
  const int stacks = 2 * (segments / 4);
  struct Ring {
    double polarAngle;
    double lift;
  };
  std::vector<Ring> rings;
  for (int i = 0; i <= stacks; ++i) {
    const double polarAngle = std::numbers::pi * i / stacks;
    if (halfHeight > 0.0 && 2 * i == stacks) {
      rings.push_back({polarAngle, halfHeight});
      rings.push_back({polarAngle, -halfHeight});
    } else {
      rings.push_back({polarAngle, 2 * i < stacks ? halfHeight : -halfHeight});
    }
  }
  ShapeMesh mesh;
  for (const Ring& ring : rings) {
    for (int j = 0; j <= slices; ++j) {  // the seam's vertices are repeated at 0 and 2 pi
      const double azimuth = 2.0 * std::numbers::pi * j / slices;
      const Vector3 normal(std::sin(ring.polarAngle) * std::cos(azimuth), std::cos(ring.polarAngle),
                           std::sin(ring.polarAngle) * std::sin(azimuth));
      addVertex(mesh, radius * normal + Vector3(0.0, ring.lift, 0.0), normal);
    }
  }
  const Index row = slices + 1;
  for (Index r = 0; r + 1 < static_cast<Index>(rings.size()); ++r) {
    for (Index j = 0; j < slices; ++j) {
      const Index a = r * row + j;
      const Index b = a + row;
      addTriangle(mesh, a, b, b + 1);
      addTriangle(mesh, a, b + 1, a + 1);
    }
  }
  return mesh;
}

ShapeMesh planeMesh(const Vector3& normal, double offset) {
  const Vector3 unit = normal.normalized();
  const Vector3 centre = unit * (offset / normal.norm());
  const Vector3 u = unit.unitOrthogonal();
  const Vector3 v = unit.cross(u);  // u x v = unit
  ShapeMesh mesh;
  addRectangle(mesh, centre, kPlaneHalfSize * u, kPlaneHalfSize * v);
  return mesh;
}

ShapeMesh flatMesh(const std::vector<Vector3>& vertices,
                   const std::vector<std::array<Index, 3>>& triangles) {
  ShapeMesh mesh;
  for (const auto& triangle : triangles) {
    const Vector3& p0 = vertices[triangle[0]];
    const Vector3& p1 = vertices[triangle[1]];
    const Vector3& p2 = vertices[triangle[2]];
    const Vector3 cross = (p1 - p0).cross(p2 - p0);
    if (cross.squaredNorm() == 0.0)
      continue;
    const Vector3 normal = cross.normalized();
    const Index first = addVertex(mesh, p0, normal);
    addVertex(mesh, p1, normal);
    addVertex(mesh, p2, normal);
    mesh.triangles.push_back({first, first + 1, first + 2});
  }
  return mesh;
}

}  // namespace

ShapeMesh shapeMesh(const ShapeDescription& shape, int segments) {
  switch (shape.kind) {
    case ShapeKind::Plane:
      return planeMesh(shape.normal, shape.offset);
    case ShapeKind::Box:
      return boxMesh(shape.halfExtents);
    case ShapeKind::Sphere:
      return roundMesh(shape.radius, 0.0, segments);
    case ShapeKind::Capsule:
      return roundMesh(shape.radius, shape.halfHeight, segments);
    case ShapeKind::TriangleMesh:
      return flatMesh(shape.vertices, shape.triangles);
  }
  return {};
}

std::vector<Vector3> smoothNormals(const cloth::Vector& positions,
                                   const std::vector<std::array<Index, 3>>& triangles) {
  std::vector<Vector3> normals(static_cast<std::size_t>(positions.size() / 3), Vector3::Zero());
  for (const auto& triangle : triangles) {
    const Vector3 p0 = cloth::particle(positions, triangle[0]);
    const Vector3 p1 = cloth::particle(positions, triangle[1]);
    const Vector3 p2 = cloth::particle(positions, triangle[2]);
    // |cross| is twice the triangle's area: the area weighting comes for free.
    const Vector3 cross = (p1 - p0).cross(p2 - p0);
    for (const Index corner : triangle)
      normals[corner] += cross;
  }
  for (Vector3& normal : normals) {
    const double length = normal.norm();
    normal = length > 0.0 ? Vector3(normal / length) : Vector3(Vector3::UnitY());
  }
  return normals;
}

}  // namespace largesteps::engine::render
