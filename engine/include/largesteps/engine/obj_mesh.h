#pragma once
// Wavefront OBJ meshes for scene files (read with tinyobjloader): a cloth with its (u, v) and
// the triangles of a static or kinematic body.
//
// What is read: `v` positions, `vt` texture coordinates and `f` faces (triangles, quads and
// convex polygons, split into triangles as a fan from the face's first corner, so a quad
// a b c d gives (a, b, c) and (a, c, d)). Normals, materials, groups, lines and points are
// ignored. Particle k of a cloth is the OBJ's vertex k + 1 (OBJ counts from 1), so pin indices
// in a scene file are OBJ vertex numbers minus one.
//
// (u, v) seams need no splitting: the cloth has one particle per OBJ vertex (`v`), and its rest
// coordinates are per triangle corner (triangle_mesh.h), so a vertex on a seam keeps a
// different (u, v) in the triangles on either side and the cloth stays connected across it.
//
// Rest shape. The rest coordinates of a corner are uvScale * (u, v), in metres: uvScale is
// metres per unit of (u, v). The warp (u) and weft (v) directions of the material come from
// the (u, v) layout, which is why the rest shape is not taken from the 3-D triangles (they
// carry no consistent warp direction). uvScale 0 means: choose it so that the rest shape has
// the area of the scaled 3-D mesh, sqrt(area in 3-D / area in (u, v)); a pattern laid out in a
// 0..1 texture square then rests at the size it is modelled at.

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "largesteps/cloth/triangle_mesh.h"
#include "largesteps/cloth/types.h"
#include "largesteps/engine/physics_world.h"

namespace largesteps::engine {

// A problem in an OBJ file: what was expected and what the file had, with the line (1-based;
// 0 when it is about the whole file). what() reads "FILE:LINE: expected WHAT, got WHAT".
class ObjFileError : public std::runtime_error {
 public:
  ObjFileError(std::filesystem::path file, int line, std::string expected, std::string got);

  const std::filesystem::path& file() const { return file_; }
  int line() const { return line_; }
  const std::string& expected() const { return expected_; }
  const std::string& got() const { return got_; }
  // "FILE:LINE" or "FILE".
  std::string location() const;

 private:
  std::filesystem::path file_;
  int line_;
  std::string expected_, got_;
};

// An OBJ file's content, triangulated, in the file's own units.
struct ObjMesh {
  std::filesystem::path file;                          // where it was read from
  std::vector<cloth::Vector3> positions;               // (vertices)
  std::vector<std::array<cloth::Index, 3>> triangles;  // (triangles) 0-based vertex indices
  // (triangles x 3) texture coordinates of each corner; empty when some face has none.
  std::vector<std::array<cloth::Vector2, 3>> uv;
  std::vector<int> triangleLines;  // (triangles) line of the face each came from (0: unknown)
  std::vector<int> vertexLines;    // (vertices) line of each `v` (0: unknown)
  int firstLineWithoutUv = 0;      // the first face without (u, v) on every corner (0: none)
};

// Reads and triangulates an OBJ file. Throws ObjFileError for a file that cannot be read, a
// syntax error, a face of fewer than three corners or with an index out of range, a
// non-finite number, and a file without faces.
ObjMesh readObj(const std::filesystem::path& file);

// Also checks, each with the OBJ line: (u, v) on every corner; no triangle of zero area in 3-D
// or in (u, v); no edge in more than two triangles (non-manifold); neighbouring triangles wound
// the same way (the bending stencils need it); every vertex in some face. Positions are
// multiplied by `scale` (m per OBJ unit); rest coordinates as above. Throws ObjFileError;
// `scale` must be positive and `uvScale` not negative (std::invalid_argument).
cloth::TriangleMesh clothMeshFromObj(const ObjMesh& obj, double scale, double uvScale);

// A body shape of the OBJ's triangles (static or kinematic bodies only: Bullet cannot simulate
// a concave mesh), positions multiplied by `scale`. Throws ObjFileError for a triangle of zero
// area.
ShapeDescription bodyShapeFromObj(const ObjMesh& obj, double scale);

}  // namespace largesteps::engine
