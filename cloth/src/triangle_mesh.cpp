#include "largesteps/cloth/triangle_mesh.h"

#include <cmath>
#include <map>
#include <sstream>
#include <utility>

namespace largesteps::cloth {

std::string validateMesh(const TriangleMesh& mesh) {
  std::ostringstream problem;
  const auto particleCount = static_cast<Index>(mesh.positions.size());
  if (particleCount == 0 || mesh.triangles.empty()) {
    return "the mesh has no particles or no triangles";
  }
  if (mesh.restCoordinates.size() != mesh.triangles.size()) {
    problem << "the mesh has " << mesh.triangles.size() << " triangles but "
            << mesh.restCoordinates.size() << " sets of rest (u, v) coordinates";
    return problem.str();
  }
  for (Index i = 0; i < particleCount; ++i) {
    if (!mesh.positions[i].allFinite()) {
      problem << "particle " << i << " has a non-finite position";
      return problem.str();
    }
  }
  std::map<std::pair<Index, Index>, int> edgeUses;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& triangle = mesh.triangles[t];
    for (int corner = 0; corner < 3; ++corner) {
      if (triangle[corner] < 0 || triangle[corner] >= particleCount) {
        problem << "triangle " << t << " names particle " << triangle[corner] << ", outside 0.."
                << particleCount - 1;
        return problem.str();
      }
    }
    if (triangle[0] == triangle[1] || triangle[1] == triangle[2] || triangle[0] == triangle[2]) {
      problem << "triangle " << t << " repeats a particle";
      return problem.str();
    }
    const auto& rest = mesh.restCoordinates[t];
    const Vector2 side1 = rest[1] - rest[0];
    const Vector2 side2 = rest[2] - rest[0];
    const double doubleArea = side1.x() * side2.y() - side2.x() * side1.y();
    const double scale = side1.squaredNorm() + side2.squaredNorm();
    if (!std::isfinite(doubleArea) || std::abs(doubleArea) <= 1e-12 * scale || scale == 0.0) {
      problem << "triangle " << t << " is degenerate in its rest (u, v) coordinates";
      return problem.str();
    }
    for (int corner = 0; corner < 3; ++corner) {
      Index a = triangle[corner];
      Index b = triangle[(corner + 1) % 3];
      if (a > b)
        std::swap(a, b);
      if (++edgeUses[{a, b}] > 2) {
        problem << "edge (" << a << ", " << b << ") is shared by more than two triangles";
        return problem.str();
      }
    }
  }
  // A particle in no triangle has no mass and no force: the system would be singular there.
  std::vector<bool> used(particleCount, false);
  for (const auto& triangle : mesh.triangles) {
    for (Index corner : triangle)
      used[corner] = true;
  }
  for (Index i = 0; i < particleCount; ++i) {
    if (!used[i]) {
      problem << "particle " << i << " belongs to no triangle";
      return problem.str();
    }
  }
  return {};
}

TriangleMesh makeGridSheet(int resolution, double width, double height, const Vector3& origin,
                           const Vector3& vAxis) {
  TriangleMesh mesh;
  const Vector3 uAxis = Vector3::UnitX();
  const double du = width / (resolution - 1);
  const double dv = height / (resolution - 1);
  auto index = [resolution](int i, int j) { return static_cast<Index>(j * resolution + i); };
  auto rest = [&](int i, int j) { return Vector2(i * du, j * dv); };
  for (int j = 0; j < resolution; ++j) {
    for (int i = 0; i < resolution; ++i) {
      mesh.positions.push_back(origin + i * du * uAxis + j * dv * vAxis);
    }
  }
  for (int j = 0; j + 1 < resolution; ++j) {
    for (int i = 0; i + 1 < resolution; ++i) {
      const Index a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1),
                  d = index(i, j + 1);
      const Vector2 ra = rest(i, j), rb = rest(i + 1, j), rc = rest(i + 1, j + 1),
                    rd = rest(i, j + 1);
      if ((i + j) % 2 == 0) {  // diagonal a-c
        mesh.triangles.push_back({a, b, c});
        mesh.restCoordinates.push_back({ra, rb, rc});
        mesh.triangles.push_back({a, c, d});
        mesh.restCoordinates.push_back({ra, rc, rd});
      } else {  // diagonal b-d
        mesh.triangles.push_back({a, b, d});
        mesh.restCoordinates.push_back({ra, rb, rd});
        mesh.triangles.push_back({b, c, d});
        mesh.restCoordinates.push_back({rb, rc, rd});
      }
    }
  }
  return mesh;
}

}  // namespace largesteps::cloth
