#pragma once
// What the renderer draws, as plain data: the camera, cloths, rigid bodies, a ground and a
// light. Nothing here owns the simulation; a cloth view points at the cloth state's positions,
// so a view built once stays current as the cloth moves (while the cloth lives).
//
// Colours are linear RGB in [0, 1] (the renderer encodes to sRGB at the end). +y is up, m.

#include <array>
#include <vector>

#include "largesteps/cloth/cloth.h"
#include "largesteps/cloth/types.h"
#include "largesteps/engine/physics_world.h"
#include "largesteps/engine/render/camera.h"

namespace largesteps::engine::render {

struct ClothView {
  // (3n) positions, particle p at entries [3p, 3p + 3): the layout of ClothState::positions.
  const cloth::Vector* positions = nullptr;
  // Particle indices, counter-clockwise seen from the front side.
  std::vector<std::array<cloth::Index, 3>> triangles;
  // (u, v) per triangle corner (m), as ClothAsset::restCoordinates; may be empty (no checker).
  std::vector<std::array<cloth::Vector2, 3>> cornerCoordinates;
  Vector3 frontColour = Vector3(0.75, 0.12, 0.10);  // the side the triangles' normals face
  Vector3 backColour = Vector3(0.15, 0.30, 0.75);
  // A checkerboard in (u, v): squares of checkerSize (m) alternate between the side's colour
  // and a darker shade of it (needs cornerCoordinates).
  bool checker = false;
  double checkerSize = 0.1;
};

struct BodyView {
  ShapeDescription shape;
  Pose pose;
  Vector3 colour = Vector3(0.55, 0.55, 0.52);
};

struct RenderScene {
  Camera camera;
  std::vector<ClothView> cloths;
  std::vector<BodyView> bodies;
  bool ground = true;  // the plane y = 0 with grid lines every metre, fading with distance
  Vector3 groundColour = Vector3(0.50, 0.50, 0.48);
  // From the scene towards the (directional) light; need not be unit, must not be zero.
  Vector3 directionToLight = Vector3(0.35, 1.0, 0.45);
  bool shadows = true;  // a shadow map of that light, filtered for soft edges
  Vector3 backgroundColour = Vector3(0.55, 0.66, 0.80);
};

// A view of the cloth, pointing at its state's positions, with its triangles and rest (u, v).
ClothView clothViewOf(const cloth::Cloth& cloth);

// Every body of the world at its current pose (PhysicsWorld::poseOf), in index order, except
// the ground plane y = 0 facing up (the scene's ground draws that one). Other planes become
// large quads. Body k gets colours[k] when there is one, the default body colour otherwise.
std::vector<BodyView> bodyViewsOf(const PhysicsWorld& world,
                                  const std::vector<Vector3>& colours = {});

}  // namespace largesteps::engine::render
