// OBJ import for scene files (engine/obj_mesh.h): positions, triangles (quads split as fans)
// and per-corner (u, v) as written, the rest shape scaled by area or by uvScale, and the meshes
// a cloth cannot be made of refused with the OBJ's file and line.

#include <catch2/catch.hpp>

#include <string>

#include "largesteps/engine/obj_mesh.h"
#include "scene_file_test_support.h"

using namespace largesteps;
using Catch::Matchers::Contains;
using cloth::Vector2;
using cloth::Vector3;
using testing::dataFolder;

TEST_CASE("OBJ import keeps positions, triangles and (u, v) and splits quads", "[scene_file]") {
  const engine::ObjMesh obj = engine::readObj(dataFolder() / "quad.obj");
  REQUIRE(obj.positions.size() == 6);
  CHECK(obj.positions[4] == Vector3(1.0, 1.0, 0.0));
  CHECK(obj.vertexLines[0] == 4);
  // A fan from each quad's first corner: (1 2 5 4) -> (0 1 4), (0 4 3).
  using Triangle = std::array<cloth::Index, 3>;
  REQUIRE(obj.triangles.size() == 4);
  CHECK(obj.triangles[0] == Triangle{0, 1, 4});
  CHECK(obj.triangles[1] == Triangle{0, 4, 3});
  CHECK(obj.triangles[2] == Triangle{1, 2, 5});
  CHECK(obj.triangles[3] == Triangle{1, 5, 4});
  CHECK(obj.triangleLines == std::vector<int>{18, 18, 19, 19});

  // By area: 2 m^2 in 3-D over 0.5 in (u, v), 2 m per unit, so the rest shape is the 3-D one.
  const cloth::TriangleMesh byArea = engine::clothMeshFromObj(obj, 1.0, 0.0);
  CHECK(byArea.positions == obj.positions);
  CHECK(byArea.triangles == obj.triangles);
  for (std::size_t t = 0; t < byArea.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      const Vector3& x = obj.positions[byArea.triangles[t][c]];
      CHECK((byArea.restCoordinates[t][c] - Vector2(x.x(), x.y())).norm() < 1e-15);
    }
  }
  const cloth::TriangleMesh scaled = engine::clothMeshFromObj(obj, 3.0, 0.25);
  CHECK(scaled.positions[5] == Vector3(6.0, 3.0, 0.0));
  CHECK(scaled.restCoordinates[2][1] == Vector2(0.25, 0.0));  // vertex 3's (1, 0)
}

TEST_CASE("OBJ import refuses meshes a cloth cannot be made of, naming the line",
          "[scene_file]") {
  auto refusal = [](const char* name) -> std::string {
    try {
      engine::clothMeshFromObj(engine::readObj(dataFolder() / name), 1.0, 0.0);
    } catch (const engine::ObjFileError& e) {
      CHECK_THAT(e.what(), Contains(name));
      CHECK_THAT(e.what(), Contains("expected"));
      return e.what();
    }
    FAIL("no ObjFileError for " << name);
    return {};
  };
  CHECK_THAT(refusal("no-uv.obj"), Contains("no-uv.obj:10: expected (u, v) on every face corner"));
  CHECK_THAT(refusal("non-manifold.obj"), Contains("non-manifold.obj:12: expected every edge in "
                                                   "at most two faces"));
  CHECK_THAT(refusal("degenerate.obj"), Contains("degenerate.obj:11: expected faces of non-zero "
                                                 "area"));
  CHECK_THAT(refusal("flipped.obj"), Contains("flipped.obj:12: expected neighbouring faces wound "
                                              "the same way"));
  CHECK_THAT(refusal("stray-vertex.obj"), Contains("stray-vertex.obj:5: expected every vertex"));
  CHECK_THAT(refusal("bad-index.obj"), Contains("bad-index.obj:8: expected vertex numbers in 1..3"));
}
