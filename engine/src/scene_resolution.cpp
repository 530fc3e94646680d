#include "scene_resolution.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "largesteps/engine/obj_mesh.h"
#include "largesteps/engine/scene_builder.h"

namespace largesteps::engine {
namespace {

using cloth::Index;
using cloth::Vector3;

std::string text(const Vector3& v) {
  std::ostringstream out;
  out << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return out.str();
}

std::string text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Every particle within `radius` of `centre`, ascending.
std::vector<Index> within(const cloth::TriangleMesh& mesh, const Vector3& centre, double radius) {
  std::vector<Index> found;
  for (Index p = 0; p < static_cast<Index>(mesh.positions.size()); ++p) {
    if ((mesh.positions[p] - centre).norm() <= radius) found.push_back(p);
  }
  return found;
}

// The particles of one selection; `path` is the selection's own key path.
std::vector<Index> select(const ParticleSelection& selection, const ClothMeshDescription& shape,
                          const cloth::TriangleMesh& mesh, const std::string& path) {
  const auto count = static_cast<Index>(mesh.positions.size());
  const bool grid = shape.kind == ClothMeshKind::Grid;
  const int n = shape.resolution;
  auto needGrid = [&](const char* key) {
    if (!grid) {
      throw SceneDescriptionError(path + "." + key,
                                  "a grid cloth (edges, corners and grid points name its sides)",
                                  "a cloth made from an OBJ mesh");
    }
  };
  auto at = [n](int i, int j) { return static_cast<Index>(j * n + i); };
  std::vector<Index> found;
  switch (selection.kind) {
    case SelectionKind::Index:
      if (selection.index < 0 || selection.index >= count) {
        throw SceneDescriptionError(path, "a particle index in 0.." + std::to_string(count - 1),
                                    std::to_string(selection.index));
      }
      found.push_back(selection.index);
      break;
    case SelectionKind::GridPoint:
      needGrid("grid");
      if (selection.i < 0 || selection.i >= n || selection.j < 0 || selection.j >= n) {
        throw SceneDescriptionError(
            path + ".grid", "[i, j] with each in 0.." + std::to_string(n - 1),
            "[" + std::to_string(selection.i) + ", " + std::to_string(selection.j) + "]");
      }
      found.push_back(at(selection.i, selection.j));
      break;
    case SelectionKind::Edge:
      needGrid("edge");
      for (int k = 0; k < n; ++k) {
        switch (selection.side) {
          case GridSide::U0: found.push_back(at(0, k)); break;
          case GridSide::U1: found.push_back(at(n - 1, k)); break;
          case GridSide::V0: found.push_back(at(k, 0)); break;
          case GridSide::V1: found.push_back(at(k, n - 1)); break;
        }
      }
      break;
    case SelectionKind::Corner: {
      needGrid("corner");
      const bool u1 = selection.corner == GridCorner::U1V0 || selection.corner == GridCorner::U1V1;
      const bool v1 = selection.corner == GridCorner::U0V1 || selection.corner == GridCorner::U1V1;
      const Index corner = at(u1 ? n - 1 : 0, v1 ? n - 1 : 0);
      found = within(mesh, mesh.positions[corner], selection.radius);
      break;
    }
    case SelectionKind::Near:
      found = within(mesh, selection.point, selection.radius);
      if (found.empty()) {
        throw SceneDescriptionError(path, "a point and radius that take in a particle",
                                    "no particle within " + text(selection.radius) + " m of " +
                                        text(selection.point));
      }
      break;
  }
  return found;
}

std::vector<Index> selectAll(const std::vector<ParticleSelection>& selections,
                             const ClothMeshDescription& shape, const cloth::TriangleMesh& mesh,
                             const std::string& path) {
  std::vector<Index> all;
  for (std::size_t k = 0; k < selections.size(); ++k) {
    const std::vector<Index> some =
        select(selections[k], shape, mesh, path + "[" + std::to_string(k) + "]");
    all.insert(all.end(), some.begin(), some.end());
  }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

// A name no earlier entry has; `what` is "body" or "cloth".
template <typename Entry>
void checkUnique(const std::vector<Entry>& entries, const std::string& list, const char* what) {
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const std::string& name = entries[k].name;
    const std::string path = list + "[" + std::to_string(k) + "].name";
    if (name.empty()) throw SceneDescriptionError(path, "a name that is not empty", "\"\"");
    for (std::size_t other = 0; other < k; ++other) {
      if (entries[other].name == name) {
        throw SceneDescriptionError(path, std::string("a name no other ") + what + " has",
                                    "\"" + name + "\", the name of " + list + "[" +
                                        std::to_string(other) + "]");
      }
    }
  }
}

}  // namespace

void checkNames(const SceneDescription& description) {
  const std::vector<RigidBodyDescription>& bodies = description.bodies;
  checkUnique(bodies, "bodies", "body");
  checkUnique(description.cloths, "cloths", "cloth");
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const RigidBodyDescription& body = bodies[k];
    const std::string path = "bodies[" + std::to_string(k) + "]";
    const bool dynamic = body.motion.kind == MotionKind::Dynamic;
    if (dynamic && (body.shape.kind == ShapeKind::Plane ||
                    body.shape.kind == ShapeKind::TriangleMesh)) {
      throw SceneDescriptionError(
          path + ".motion.type",
          "\"static\", \"keyframed\" or \"oscillate\" for a plane or a mesh (Bullet simulates "
          "only boxes, spheres and capsules)",
          "\"dynamic\"");
    }
    if (body.parent.empty()) continue;
    const auto parent = std::find_if(bodies.begin(), bodies.begin() + static_cast<long>(k),
                                     [&](const auto& b) { return b.name == body.parent; });
    if (parent == bodies.begin() + static_cast<long>(k)) {
      throw SceneDescriptionError(path + ".parent", "the name of a body listed before this one",
                                  "\"" + body.parent + "\"");
    }
    if (dynamic || parent->motion.kind == MotionKind::Dynamic) {
      throw SceneDescriptionError(
          path + ".parent", "a parent and child that are not dynamic (Bullet moves those)",
          "\"" + body.parent + "\" and a " + (dynamic ? "dynamic child" : "dynamic parent"));
    }
  }
  const std::string& follow = description.camera.follow;
  if (!follow.empty() && std::none_of(bodies.begin(), bodies.end(),
                                      [&](const auto& b) { return b.name == follow; })) {
    throw SceneDescriptionError("camera.follow", "the name of a body (or nothing)",
                                "\"" + follow + "\"");
  }
}

cloth::TriangleMesh describedClothMesh(const ClothDescription& cloth, const std::string& path) {
  const ClothMeshDescription& shape = cloth.mesh;
  cloth::TriangleMesh mesh;
  if (shape.kind == ClothMeshKind::Grid) {
    if (shape.resolution < 2) {
      throw SceneDescriptionError(path + ".mesh.resolution", "an integer >= 2",
                                  std::to_string(shape.resolution));
    }
    if (!(std::isfinite(shape.width) && shape.width > 0.0 && std::isfinite(shape.height) &&
          shape.height > 0.0)) {
      throw SceneDescriptionError(path + ".mesh", "a width and height > 0 (m)",
                                  text(shape.width) + " x " + text(shape.height));
    }
    // u along +x and v along +z from the local origin; the pose below places it.
    mesh = cloth::makeGridSheet(shape.resolution, shape.width, shape.height, Vector3::Zero(),
                                Vector3::UnitZ());
  } else {
    mesh = clothMeshFromObj(shape.obj, shape.scale, shape.uvScale);
  }
  // Skipping the identity keeps a grid's positions bit for bit those of makeGridSheet with the
  // pose's position as its origin (as the built-in scenes make them).
  const Pose pose = cloth.pose.pose();
  const bool turned = cloth.pose.rotation.angleDegrees != 0.0;
  for (Vector3& x : mesh.positions) x = turned ? pose.toWorld(x) : Vector3(x + pose.position);
  return mesh;
}

ClothHolds resolveHolds(const ClothDescription& cloth, const cloth::TriangleMesh& mesh,
                        const std::vector<RigidBodyDescription>& bodies, const std::string& path) {
  ClothHolds holds;
  holds.pins = selectAll(cloth.pins, cloth.mesh, mesh, path + ".pins");
  // Who holds each particle, for the message when a second one wants it.
  std::map<Index, std::string> holder;
  for (const Index p : holds.pins) holder.emplace(p, path + ".pins");
  for (std::size_t k = 0; k < cloth.attachments.size(); ++k) {
    const AttachmentDescription& attachment = cloth.attachments[k];
    const std::string here = path + ".attachments[" + std::to_string(k) + "]";
    const auto body = std::find_if(bodies.begin(), bodies.end(), [&](const auto& b) {
      return b.name == attachment.body;
    });
    if (body == bodies.end()) {
      std::string names;
      for (const auto& b : bodies) names += (names.empty() ? "" : ", ") + b.name;
      throw SceneDescriptionError(
          here + ".body",
          bodies.empty() ? "the name of a body (the scene has none)" : "one of the bodies " + names,
          "\"" + attachment.body + "\"");
    }
    ClothHolds::Attachment held;
    held.body = static_cast<int>(body - bodies.begin());
    held.particles = selectAll(attachment.particles, cloth.mesh, mesh, here + ".particles");
    if (held.particles.empty()) {
      throw SceneDescriptionError(here + ".particles", "a selection of at least one particle",
                                  "none");
    }
    for (const Index p : held.particles) {
      const auto [previous, fresh] = holder.emplace(p, here);
      if (!fresh) {
        throw SceneDescriptionError(here + ".particles",
                                    "particles that no pin or other attachment holds",
                                    "particle " + std::to_string(p) + ", held by " +
                                        previous->second);
      }
    }
    holds.attachments.push_back(std::move(held));
  }
  return holds;
}

}  // namespace largesteps::engine
