#pragma once
// A scene as plain data: what a scene file says (docs/scene_format.md), every field with its
// default and unit. loadSceneFile (scene_file.h) fills and checks it from JSON; buildScene
// (scene_builder.h) turns it into an engine::Scene. A game or a test may also fill one in code.
//
// Units: lengths m, masses kg, times s, angles degrees (as in the file; the builder converts),
// colours linear RGB in 0..1. +y is up. Where a field is a cloth:: settings struct, its defaults
// and units are that struct's (material.h, solver_settings.h, adaptive_stepper.h, contact.h).

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "largesteps/cloth/adaptive_stepper.h"
#include "largesteps/cloth/contact.h"
#include "largesteps/cloth/integrator.h"
#include "largesteps/cloth/material.h"
#include "largesteps/cloth/solver_settings.h"
#include "largesteps/cloth/types.h"
#include "largesteps/engine/obj_mesh.h"
#include "largesteps/engine/physics_world.h"

namespace largesteps::engine {

using Colour = cloth::Vector3;  // linear RGB, each in 0..1

// A rotation by angleDegrees about axis (any length but zero; right-handed).
struct RotationDescription {
  cloth::Vector3 axis = cloth::Vector3::UnitY();
  double angleDegrees = 0.0;

  Eigen::Quaterniond quaternion() const {
    return Eigen::Quaterniond(
        Eigen::AngleAxisd(angleDegrees * std::numbers::pi / 180.0, axis.normalized()));
  }
};

// x_parent = rotation * x_local + position.
struct PoseDescription {
  cloth::Vector3 position = cloth::Vector3::Zero();  // m
  RotationDescription rotation;

  Pose pose() const { return Pose::at(position, rotation.quaternion()); }
};

// Air on every cloth of the scene (cloth/aerodynamics.h's AirSettings, field for field, with
// its defaults and units). Off unless a scene file has a "wind" object.
struct WindDescription {
  bool enabled = false;
  double density = 1.2;         // kg/m^3
  double dragCoefficient = 1.2;  // dimensionless
  double liftCoefficient = 0.3;  // dimensionless
  cloth::Vector3 windVelocity = cloth::Vector3::Zero();  // m/s, the mean wind
  double gustStrength = 0.0;    // fraction of the mean speed
  double gustPeriod = 3.0;      // s
  double gustLength = 6.0;      // m
  double turbulence = 0.0;      // fraction of the mean speed
  int seed = 0;
};

struct CameraDescription {
  cloth::Vector3 position = cloth::Vector3(0.0, 1.5, 3.0);  // m
  cloth::Vector3 target = cloth::Vector3(0.0, 0.75, 0.0);   // m, the point looked at
  double fieldOfViewDegrees = 40.0;                         // vertical
  // A body's name: the camera keeps followOffset from that body's position and looks at it.
  // Empty: the camera stays where it is.
  std::string follow;
  cloth::Vector3 followOffset = cloth::Vector3(0.0, 1.0, 3.0);  // m, world axes
};

struct RenderDescription {
  int width = 1280;  // pixels
  int height = 720;  // pixels
};

// A body's shape in its own frame (the engine's ShapeKind; TriangleMesh comes from an OBJ).
struct BodyShapeDescription {
  ShapeKind kind = ShapeKind::Box;
  cloth::Vector3 normal = cloth::Vector3::UnitY();  // plane: the body is below normal . x = offset
  double offset = 0.0;                              // plane, m
  cloth::Vector3 size = cloth::Vector3::Constant(1.0);  // box: full edge lengths, m
  double radius = 0.5;                                  // sphere and capsule, m
  double length = 1.0;  // capsule: length of the cylinder part along local y, m
  double scale = 1.0;   // mesh: m per OBJ unit
  ObjMesh obj;          // mesh: the OBJ file's content (loadSceneFile reads it)
};

enum class MotionKind {
  Static,     // stays at its pose
  Keyframed,  // kinematic, through keys (linear in position, slerp in rotation)
  Oscillate,  // kinematic, swinging about a pivot and axis
  Dynamic,    // simulated by Bullet
};

struct KeyDescription {
  double time = 0.0;  // s
  PoseDescription pose;
};

// The swing: the body's pose turned about the line through pivot along axis by
//   angle(t) = amplitude sin(2 pi (tau - start) / period + phase),  tau = t clamped to
// [start, stop], so the body holds its start angle before start and its stop angle after stop.
struct OscillationDescription {
  cloth::Vector3 pivot = cloth::Vector3::Zero();  // m, in the parent's frame (or the world's)
  cloth::Vector3 axis = cloth::Vector3::UnitZ();  // any length but zero
  double amplitudeDegrees = 30.0;
  double period = 1.0;  // s
  double phaseDegrees = 0.0;
  double start = 0.0;                                      // s
  double stop = std::numeric_limits<double>::infinity();  // s; infinity: never stops
};

struct MotionDescription {
  MotionKind kind = MotionKind::Static;
  std::vector<KeyDescription> keys;    // keyframed: times strictly increasing, at least one
  OscillationDescription oscillation;  // oscillate
  double mass = 1.0;                   // dynamic, kg
  cloth::Vector3 velocity = cloth::Vector3::Zero();                // dynamic, initial, m/s
  cloth::Vector3 angularVelocityDegrees = cloth::Vector3::Zero();  // dynamic, initial, deg/s
};

struct RigidBodyDescription {
  std::string name;  // unique, not empty
  BodyShapeDescription shape;
  // Static and dynamic: where the body is (at time 0). Oscillate: the pose at angle 0.
  // Keyframed: unused (the keys say). All in the parent's frame when there is a parent.
  PoseDescription pose;
  MotionDescription motion;
  // A body listed earlier, not dynamic: this body's world pose at t is parent(t) * own(t), so
  // a limb swings about a torso walking along its keys. Empty: the world.
  std::string parent;
  double friction = 0.5;    // Coulomb coefficient (dimensionless)
  double thickness = 0.01;  // m: the cloth rests this far out of the surface
  bool coupled = true;      // dynamic: the cloth's impulses push the body
  Colour colour = Colour(0.6, 0.6, 0.6);
};

enum class ClothMeshKind { Grid, Obj };

struct ClothMeshDescription {
  ClothMeshKind kind = ClothMeshKind::Grid;
  // Grid (cloth::makeGridSheet): resolution x resolution particles over width x height metres;
  // u along local +x, v along local +z, particle (i, j) = index j * resolution + i at
  // (i width / (resolution - 1), 0, j height / (resolution - 1)).
  int resolution = 32;
  double width = 1.0;   // m
  double height = 1.0;  // m
  // Obj (obj_mesh.h): positions times scale; rest coordinates uvScale (u, v) (0: by area).
  ObjMesh obj;          // the file's content (loadSceneFile reads it)
  double scale = 1.0;   // m per OBJ unit
  double uvScale = 0.0;  // m per unit of (u, v); 0: the rest shape gets the 3-D mesh's area
};

// Particles named in a scene file, resolved against the mesh (particle_selection.h).
enum class SelectionKind {
  Index,      // one particle by index
  GridPoint,  // grid: particle (i, j)
  Edge,       // grid: a whole side
  Corner,     // grid: a corner, and every particle within radius of it
  Near,       // every particle within radius of a point
};
enum class GridSide { U0, U1, V0, V1 };  // U0: i = 0 (u = 0), V1: j = resolution - 1, ...
enum class GridCorner { U0V0, U1V0, U0V1, U1V1 };

struct ParticleSelection {
  SelectionKind kind = SelectionKind::Index;
  cloth::Index index = 0;   // Index
  int i = 0, j = 0;         // GridPoint
  GridSide side = GridSide::V0;
  GridCorner corner = GridCorner::U0V0;
  cloth::Vector3 point = cloth::Vector3::Zero();  // Near, m (world, initial positions)
  double radius = 0.0;  // Corner and Near, m (initial positions); Corner 0: the corner only
};

// Pins that ride with a body (body_attachments.h).
struct AttachmentDescription {
  std::string body;
  std::vector<ParticleSelection> particles;
};

struct SolverDescription {
  cloth::IntegratorKind integrator = cloth::IntegratorKind::ImplicitEuler;
  cloth::PcgSettings linearSolver;  // tolerance, maxIterations, preconditioner, stopping rule
  cloth::StepperSettings stepper;   // step sizes, stretch and strain limits
  int threads = 0;                  // 0: every core
  double budgetMs = 0.0;            // CPU ms per frame; 0: none
};

struct ClothDescription {
  std::string name;  // unique among the cloths, not empty
  ClothMeshDescription mesh;
  PoseDescription pose;  // places the mesh: x_world = pose * x_mesh
  cloth::ClothMaterial material;
  std::vector<ParticleSelection> pins;  // fixed where they start
  std::vector<AttachmentDescription> attachments;
  cloth::ContactSettings contact;  // selfContact and thickness come from the file
  Colour frontColour = Colour(0.8, 0.25, 0.2);  // the side the counter-clockwise normal faces
  Colour backColour = Colour(0.9, 0.8, 0.6);
  SolverDescription solver;
};

struct SceneDescription {
  std::string name;             // default: the file's name without extension
  std::filesystem::path file;   // the scene file it came from; empty when made in code
  double framesPerSecond = 30.0;
  int frames = 120;
  cloth::Vector3 gravity = cloth::Vector3(0.0, -9.81, 0.0);  // m/s^2, bodies and cloths
  WindDescription wind;
  CameraDescription camera;
  RenderDescription render;
  // In world order: body k of the built world is bodies[k], component k of the loop cloths[k].
  std::vector<RigidBodyDescription> bodies;
  std::vector<ClothDescription> cloths;
};

}  // namespace largesteps::engine
