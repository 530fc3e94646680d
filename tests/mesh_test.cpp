// A mesh the solver cannot use is refused with a sentence naming the problem, never simulated.

#include <catch2/catch.hpp>
#include <limits>
#include <stdexcept>

#include "largesteps/cloth/cloth_asset.h"

using namespace largesteps::cloth;

namespace {

TriangleMesh twoTriangles() {
  TriangleMesh mesh;
  mesh.positions = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(1, 1, 0), Vector3(0, 1, 0)};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.restCoordinates = {{Vector2(0, 0), Vector2(1, 0), Vector2(1, 1)},
                          {Vector2(0, 0), Vector2(1, 1), Vector2(0, 1)}};
  return mesh;
}

void requireProblem(const TriangleMesh& mesh, const std::string& expected) {
  const std::string problem = validateMesh(mesh);
  CAPTURE(problem, expected);
  REQUIRE(problem.find(expected) != std::string::npos);
  REQUIRE_THROWS_AS(ClothAsset::fromMesh(mesh), std::invalid_argument);
}

}  // namespace

TEST_CASE("a good mesh passes and builds an asset with one bend stencil", "[mesh]") {
  const TriangleMesh mesh = twoTriangles();
  CHECK(validateMesh(mesh).empty());
  const auto asset = ClothAsset::fromMesh(mesh);
  CHECK(asset->bends().size() == 1);
  CHECK(asset->totalRestArea() == Approx(1.0));
}

TEST_CASE("bad meshes are refused with the reason", "[mesh]") {
  SECTION("a particle in no triangle") {
    TriangleMesh mesh = twoTriangles();
    mesh.positions.push_back(Vector3(5, 5, 5));
    requireProblem(mesh, "particle 4 belongs to no triangle");
  }
  SECTION("an index out of range") {
    TriangleMesh mesh = twoTriangles();
    mesh.triangles[1][2] = 7;
    requireProblem(mesh, "triangle 1 names particle 7");
  }
  SECTION("a degenerate rest triangle") {
    TriangleMesh mesh = twoTriangles();
    mesh.restCoordinates[0][2] = Vector2(2, 0);
    requireProblem(mesh, "triangle 0 is degenerate");
  }
  SECTION("an edge shared by three triangles") {
    TriangleMesh mesh = twoTriangles();
    mesh.positions.push_back(Vector3(0.5, 0.5, 1));
    mesh.triangles.push_back({0, 2, 4});
    mesh.restCoordinates.push_back({Vector2(0, 0), Vector2(1, 1), Vector2(1, -1)});
    requireProblem(mesh, "shared by more than two triangles");
  }
  SECTION("a non-finite position") {
    TriangleMesh mesh = twoTriangles();
    mesh.positions[2].x() = std::numeric_limits<double>::quiet_NaN();
    requireProblem(mesh, "particle 2 has a non-finite position");
  }
  SECTION("rest coordinates missing") {
    TriangleMesh mesh = twoTriangles();
    mesh.restCoordinates.pop_back();
    requireProblem(mesh, "2 triangles but 1 sets of rest");
  }
}
