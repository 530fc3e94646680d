#pragma once
// The readers of the parts of a scene file, one per kind of object (scene_file.cpp: the scene,
// camera, wind and render settings and the shared pose; scene_file_bodies.cpp: rigid bodies;
// scene_file_cloths.cpp: cloths). Each takes a JSON value at its key path and returns the
// description with every omitted key at its default, or throws SceneFileError.

#include <filesystem>

#include "json_reader.h"
#include "largesteps/engine/obj_mesh.h"
#include "largesteps/engine/scene_description.h"
#include "largesteps/engine/scene_file.h"

namespace largesteps::engine::scene_file {

// The scene file being read: where relative OBJ paths start.
struct Source {
  std::filesystem::path file;    // as given, for messages
  std::filesystem::path folder;  // its folder, absolute
};

// {"position": [x, y, z], "rotation": {"axis": [x, y, z], "angle": degrees}}; omitted keys
// keep `fallback`'s.
PoseDescription readPose(const json::Value& value, const PoseDescription& fallback);
RotationDescription readRotation(const json::Value& value, const RotationDescription& fallback);

// The OBJ named by the string `value`: found (scene_file.h says where) and read. Throws
// SceneFileError at the value's path for a missing file or one that is not a valid OBJ.
ObjMesh readObjAt(const json::Value& value, const Source& source);
// The SceneFileError at `keyPath` (the key that names the OBJ) for a problem in the OBJ file;
// its got part ends with the OBJ's file and line.
SceneFileError objFileProblem(const Source& source, const std::string& keyPath,
                              const ObjFileError& error);

RigidBodyDescription readBody(const json::Value& value, int index, const Source& source);
ClothDescription readCloth(const json::Value& value, int index, const Source& source);

}  // namespace largesteps::engine::scene_file
