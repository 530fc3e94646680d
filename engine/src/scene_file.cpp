// The scene file's top level (docs/scene_format.md): the file and its JSON syntax, the scene's
// own keys, camera, render and wind, the pose shared by bodies and cloths, OBJ lookup, and the
// checks that need the whole description (names, meshes, pins) before it is handed out.

#include "largesteps/engine/scene_file.h"

#include <fstream>
#include <limits>
#include <sstream>

#include "largesteps/engine/scene_builder.h"
#include "scene_file_parts.h"
#include "scene_resolution.h"

namespace largesteps::engine {
namespace {

using json::Object;
using json::Range;
using json::Value;

// nlohmann-json reports a syntax error at a byte offset; people look for lines and columns.
std::pair<int, int> lineAndColumn(const std::string& text, std::size_t byte) {
  int line = 1, column = 1;
  for (std::size_t k = 0; k + 1 < byte && k < text.size(); ++k) {
    if (text[k] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

// The part of nlohmann's message after "parse error at line L, column C: ".
std::string syntaxProblem(const std::string& message) {
  const std::size_t colon = message.find(": ", message.find("parse error"));
  return colon == std::string::npos ? message : message.substr(colon + 2);
}

nlohmann::json parse(const std::filesystem::path& file) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw SceneFileError(file, "", "an existing scene file", "no such file");
  }
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw SceneFileError(file, "", "a readable scene file", "one that cannot be opened");
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  const std::string text = buffer.str();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const auto [line, column] = lineAndColumn(text, e.byte);
    throw SceneFileError(file, line, column, "valid JSON", syntaxProblem(e.what()));
  }
}

WindDescription readWind(const Value& value) {
  Object wind(value);
  WindDescription d;
  d.enabled = wind.boolean("enabled", true);  // a scene that has a wind wants it
  d.density = wind.number("density", d.density, Range::nonNegative("kg/m^3"));
  d.dragCoefficient = wind.number("drag", d.dragCoefficient, Range::nonNegative());
  d.liftCoefficient = wind.number("lift", d.liftCoefficient, Range::nonNegative());
  d.windVelocity = wind.vector3("velocity", d.windVelocity, "m/s");
  d.gustStrength = wind.number("gustStrength", d.gustStrength, Range::nonNegative());
  d.gustPeriod = wind.number("gustPeriod", d.gustPeriod, Range::positive("s"));
  d.gustLength = wind.number("gustLength", d.gustLength, Range::positive("m"));
  d.turbulence = wind.number("turbulence", d.turbulence, Range::nonNegative());
  d.seed = wind.integer("seed", d.seed, 0, std::numeric_limits<int>::max());
  wind.finish();
  return d;
}

CameraDescription readCamera(const Value& value) {
  Object camera(value);
  CameraDescription d;
  d.position = camera.vector3("position", d.position, "m");
  d.target = camera.vector3("target", d.target, "m");
  d.fieldOfViewDegrees = camera.number(
      "fieldOfView", d.fieldOfViewDegrees,
      Range{.min = 0.0, .max = 180.0, .excludeMin = true, .excludeMax = true, .unit = "degrees"});
  d.follow = camera.string("follow", d.follow);
  d.followOffset = camera.vector3("followOffset", d.followOffset, "m");
  camera.finish();
  if (d.follow.empty() && (d.position - d.target).norm() == 0.0)
    value.fail("a position and a target that differ", "the same point twice");
  return d;
}

RenderDescription readRender(const Value& value) {
  Object render(value);
  RenderDescription d;
  d.width = render.integer("width", d.width, 1, 16384);
  d.height = render.integer("height", d.height, 1, 16384);
  render.finish();
  return d;
}

// The checks that need more than one key: names, the cloths' meshes and their pins.
void checkWhole(const SceneDescription& scene, const scene_file::Source& source) {
  try {
    checkNames(scene);
    for (std::size_t k = 0; k < scene.cloths.size(); ++k) {
      const std::string path = "cloths[" + std::to_string(k) + "]";
      cloth::TriangleMesh mesh;
      try {
        mesh = describedClothMesh(scene.cloths[k], path);
      } catch (const ObjFileError& e) {
        throw scene_file::objFileProblem(source, path + ".mesh.file", e);
      }
      resolveHolds(scene.cloths[k], mesh, scene.bodies, path);
    }
  } catch (const SceneDescriptionError& e) {
    throw SceneFileError(source.file, e.keyPath(), e.expected(), e.got());
  }
}

}  // namespace

SceneFileError::SceneFileError(std::filesystem::path file, std::string keyPath,
                               std::string expected, std::string got)
    : std::runtime_error(file.string() + ": " + (keyPath.empty() ? "" : keyPath + ": ") +
                         "expected " + expected + ", got " + got),
      file_(std::move(file)),
      keyPath_(std::move(keyPath)),
      expected_(std::move(expected)),
      got_(std::move(got)) {}

SceneFileError::SceneFileError(std::filesystem::path file, int line, int column,
                               std::string expected, std::string got)
    : std::runtime_error(file.string() + ":" + std::to_string(line) + ":" +
                         std::to_string(column) + ": expected " + expected + ", got " + got),
      file_(std::move(file)),
      line_(line),
      column_(column),
      expected_(std::move(expected)),
      got_(std::move(got)) {}

namespace scene_file {

RotationDescription readRotation(const Value& value, const RotationDescription& fallback) {
  Object rotation(value);
  RotationDescription d = fallback;
  d.axis = rotation.direction("axis", d.axis);
  d.angleDegrees = rotation.number("angle", d.angleDegrees, Range::any("degrees"));
  rotation.finish();
  return d;
}

PoseDescription readPose(const Value& value, const PoseDescription& fallback) {
  Object pose(value);
  PoseDescription d = fallback;
  d.position = pose.vector3("position", d.position, "m");
  if (const auto rotation = pose.get("rotation")) d.rotation = readRotation(*rotation, d.rotation);
  pose.finish();
  return d;
}

ObjMesh readObjAt(const Value& value, const Source& source) {
  const std::filesystem::path name = value.string();
  std::vector<std::filesystem::path> candidates;
  if (name.is_absolute()) {
    candidates.push_back(name);
  } else {
    candidates.push_back(source.folder / name);
    for (std::filesystem::path folder = source.folder;; folder = folder.parent_path()) {
      candidates.push_back(folder / "assets" / name);
      if (folder == folder.parent_path()) break;
    }
  }
  for (const std::filesystem::path& candidate : candidates) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(candidate, error)) continue;
    try {
      return readObj(candidate.lexically_normal());
    } catch (const ObjFileError& e) {
      throw objFileProblem(source, value.path(), e);
    }
  }
  value.fail(name.is_absolute()
                 ? "an existing OBJ file"
                 : "an OBJ file in the scene file's folder or in an assets/ folder at or above it",
             json::describe(value.json()) + ", which is not there");
}

SceneFileError objFileProblem(const Source& source, const std::string& keyPath,
                              const ObjFileError& error) {
  return SceneFileError(source.file, keyPath, error.expected(),
                        error.got() + " (" + error.location() + ")");
}

}  // namespace scene_file

SceneDescription loadSceneFile(const std::filesystem::path& file) {
  const nlohmann::json root = parse(file);
  std::error_code error;
  const std::filesystem::path absolute = std::filesystem::absolute(file, error);
  const scene_file::Source source{file, (error ? file : absolute).parent_path()};

  Object top(Value(root, "", file));
  SceneDescription scene;
  scene.file = file;
  scene.name = top.string("name", file.stem().string());
  scene.framesPerSecond = top.number("framesPerSecond", scene.framesPerSecond,
                                     Range{.min = 0.0, .max = 10000.0, .excludeMin = true,
                                           .unit = "frames per second"});
  scene.frames = top.integer("frames", scene.frames, 1, 10'000'000);
  scene.gravity = top.vector3("gravity", scene.gravity, "m/s^2");
  if (const auto wind = top.get("wind")) scene.wind = readWind(*wind);
  if (const auto camera = top.get("camera")) scene.camera = readCamera(*camera);
  if (const auto render = top.get("render")) scene.render = readRender(*render);
  if (const auto bodies = top.get("bodies")) {
    const std::vector<Value> list = bodies->elements("bodies ({...})");
    for (std::size_t k = 0; k < list.size(); ++k)
      scene.bodies.push_back(scene_file::readBody(list[k], static_cast<int>(k), source));
  }
  if (const auto cloths = top.get("cloths")) {
    const std::vector<Value> list = cloths->elements("cloths ({...})");
    for (std::size_t k = 0; k < list.size(); ++k)
      scene.cloths.push_back(scene_file::readCloth(list[k], static_cast<int>(k), source));
  }
  top.finish();
  checkWhole(scene, source);
  return scene;
}

}  // namespace largesteps::engine
