// Rigid bodies in a scene file (docs/scene_format.md, "bodies"): shape, pose, motion, parent,
// friction, thickness, coupling and colour.

#include "scene_file_parts.h"

namespace largesteps::engine::scene_file {
namespace {

using json::Object;
using json::Range;
using json::Value;

BodyShapeDescription readShape(const Value& value, const Source& source) {
  Object shape(value);
  BodyShapeDescription d;
  const int type = shape.choice("type", 1, {"plane", "box", "sphere", "capsule", "mesh"});
  constexpr ShapeKind kinds[] = {ShapeKind::Plane, ShapeKind::Box, ShapeKind::Sphere,
                                 ShapeKind::Capsule, ShapeKind::TriangleMesh};
  d.kind = kinds[type];
  switch (d.kind) {
    case ShapeKind::Plane:
      d.normal = shape.direction("normal", d.normal);
      d.offset = shape.number("offset", d.offset, Range::any("m"));
      break;
    case ShapeKind::Box:
      d.size = shape.vector3("size", d.size, "m");
      if (!(d.size.minCoeff() > 0.0))
        shape.get("size")->fail("an array of 3 numbers > 0 (m, the box's edge lengths)");
      break;
    case ShapeKind::Sphere:
      d.radius = shape.number("radius", d.radius, Range::positive("m"));
      break;
    case ShapeKind::Capsule:
      d.radius = shape.number("radius", d.radius, Range::positive("m"));
      d.length = shape.number("length", d.length, Range::nonNegative("m"));
      break;
    case ShapeKind::TriangleMesh: {
      d.scale = shape.number("scale", d.scale, Range::positive("m per OBJ unit"));
      const Value file = shape.required("file", "a string (the path of an OBJ file)");
      d.obj = readObjAt(file, source);
      try {
        bodyShapeFromObj(d.obj, d.scale);  // its checks, here where the key path is known
      } catch (const ObjFileError& e) {
        throw objFileProblem(source, file.path(), e);
      }
      break;
    }
  }
  shape.finish();
  return d;
}

std::vector<KeyDescription> readKeys(const Value& value, const PoseDescription& pose) {
  std::vector<KeyDescription> keys;
  for (const Value& element : value.elements("keys ({\"time\": s, \"position\": ...})")) {
    Object key(element);
    KeyDescription d;
    const double after = keys.empty() ? -std::numeric_limits<double>::infinity()
                                      : keys.back().time;
    d.time = key.number("time", keys.empty() ? 0.0 : after,
                        Range{.min = after, .excludeMin = true,
                              .unit = keys.empty() ? "s" : "s, after the previous key"});
    if (!keys.empty() && !key.has("time"))
      element.fail("a \"time\" (s) on every key after the first", "none");
    d.pose = pose;
    d.pose.position = key.vector3("position", pose.position, "m");
    if (const auto rotation = key.get("rotation"))
      d.pose.rotation = readRotation(*rotation, pose.rotation);
    key.finish();
    keys.push_back(d);
  }
  if (keys.empty()) value.fail("at least one key");
  return keys;
}

OscillationDescription readOscillation(Object& motion, const PoseDescription& pose) {
  OscillationDescription d;
  d.pivot = motion.vector3("pivot", pose.position, "m");
  d.axis = motion.direction("axis", d.axis);
  d.amplitudeDegrees = motion.number("amplitude", d.amplitudeDegrees, Range::any("degrees"));
  d.period = motion.number("period", d.period, Range::positive("s"));
  d.phaseDegrees = motion.number("phase", d.phaseDegrees, Range::any("degrees"));
  d.start = motion.number("start", d.start, Range::any("s"));
  d.stop = motion.number("stop", d.stop,
                         Range{.min = d.start, .excludeMin = true, .unit = "s, after start"});
  return d;
}

MotionDescription readMotion(const Value& value, const PoseDescription& pose) {
  const std::vector<std::string_view> types = {"static", "keyframed", "oscillate", "dynamic"};
  constexpr MotionKind kinds[] = {MotionKind::Static, MotionKind::Keyframed,
                                  MotionKind::Oscillate, MotionKind::Dynamic};
  MotionDescription d;
  // "motion": "static" is short for {"type": "static"}.
  if (value.json().is_string()) {
    d.kind = kinds[value.choice(types)];
    if (d.kind == MotionKind::Keyframed) value.fail("an object with its \"keys\"");
    d.oscillation.pivot = pose.position;
    return d;
  }
  Object motion(value);
  d.kind = kinds[motion.choice("type", 0, types)];
  switch (d.kind) {
    case MotionKind::Static:
      break;
    case MotionKind::Keyframed:
      d.keys = readKeys(motion.required("keys", "an array of keys"), pose);
      break;
    case MotionKind::Oscillate:
      d.oscillation = readOscillation(motion, pose);
      break;
    case MotionKind::Dynamic:
      d.mass = motion.number("mass", d.mass, Range::positive("kg"));
      d.velocity = motion.vector3("velocity", d.velocity, "m/s");
      d.angularVelocityDegrees =
          motion.vector3("angularVelocity", d.angularVelocityDegrees, "degrees/s");
      break;
  }
  motion.finish();
  return d;
}

}  // namespace

RigidBodyDescription readBody(const Value& value, int index, const Source& source) {
  Object body(value);
  RigidBodyDescription d;
  d.name = body.string("name", "body" + std::to_string(index));
  if (const auto shape = body.get("shape")) d.shape = readShape(*shape, source);
  if (const auto pose = body.get("pose")) d.pose = readPose(*pose, d.pose);
  if (const auto motion = body.get("motion")) {
    d.motion = readMotion(*motion, d.pose);
  } else {
    d.motion.oscillation.pivot = d.pose.position;
  }
  d.parent = body.string("parent", d.parent);
  d.friction = body.number("friction", d.friction, Range::nonNegative());
  d.thickness = body.number("thickness", d.thickness, Range::positive("m"));
  d.coupled = body.boolean("coupled", d.coupled);
  d.colour = body.colour("colour", d.colour);
  body.finish();
  return d;
}

}  // namespace largesteps::engine::scene_file
