#pragma once
// What a description names and what must be resolved against something else: bodies named by
// parents, attachments and the camera, a cloth's mesh (a grid or an OBJ, placed by its pose) and
// the particles its pins and attachments select. Shared by the loader, which checks all of it
// before anything is built, and the builder, which uses it; problems are SceneDescriptionError
// with the key path a scene file would have.

#include <string>
#include <utility>
#include <vector>

#include "largesteps/cloth/triangle_mesh.h"
#include "largesteps/engine/scene_description.h"

namespace largesteps::engine {

// Body names (not empty, unique), parents (listed earlier; neither parent nor child dynamic),
// shapes Bullet cannot simulate as dynamic, the camera's body and cloth names (not empty,
// unique).
void checkNames(const SceneDescription& description);

// The cloth's mesh in world coordinates at its initial pose. Throws ObjFileError for an OBJ a
// cloth cannot be made of, SceneDescriptionError for grid sizes out of range.
cloth::TriangleMesh describedClothMesh(const ClothDescription& cloth, const std::string& path);

struct ClothHolds {
  std::vector<cloth::Index> pins;  // ascending
  struct Attachment {
    int body = -1;  // index in the description's bodies
    std::vector<cloth::Index> particles;  // ascending
  };
  std::vector<Attachment> attachments;
};

// The particles of the pins and attachments of `cloth` (whose key path is `path`, for example
// "cloths[0]"), against its mesh. Throws SceneDescriptionError for a selection outside the
// cloth, a grid selection on an OBJ cloth, a selection of no particle, an unknown body, and a
// particle held twice (by the pins and an attachment, or by two attachments).
ClothHolds resolveHolds(const ClothDescription& cloth, const cloth::TriangleMesh& mesh,
                        const std::vector<RigidBodyDescription>& bodies, const std::string& path);

}  // namespace largesteps::engine
