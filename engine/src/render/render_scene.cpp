#include "largesteps/engine/render/render_scene.h"

#include <cmath>

namespace largesteps::engine::render {

ClothView clothViewOf(const cloth::Cloth& cloth) {
  ClothView view;
  view.positions = &cloth.state().positions;
  const auto& triangles = cloth.asset().triangles();
  view.triangles.reserve(triangles.size());
  for (const cloth::TriangleConstants& triangle : triangles) {
    view.triangles.push_back(triangle.particles);
  }
  view.cornerCoordinates = cloth.asset().restCoordinates();
  return view;
}

namespace {

// The ground the scene draws itself: a plane through y = 0 (within 0.1 mm) facing +y (within
// about 0.1 degree).
bool isGroundPlane(const ShapeDescription& shape, const Pose& pose) {
  const Vector3 localNormal = shape.normal.normalized();
  const Vector3 worldNormal = pose.orientation * localNormal;
  const Vector3 pointOnPlane = pose.toWorld(localNormal * (shape.offset / shape.normal.norm()));
  return worldNormal.y() > 1.0 - 1e-6 && std::abs(pointOnPlane.y()) < 1e-4;
}

}  // namespace

std::vector<BodyView> bodyViewsOf(const PhysicsWorld& world, const std::vector<Vector3>& colours) {
  std::vector<BodyView> views;
  views.reserve(static_cast<std::size_t>(world.bodyCount()));
  for (int index = 0; index < world.bodyCount(); ++index) {
    BodyView view;
    view.shape = world.shapeOf(index);
    view.pose = world.poseOf(index);
    if (static_cast<std::size_t>(index) < colours.size())
      view.colour = colours[static_cast<std::size_t>(index)];
    if (view.shape.kind == ShapeKind::Plane && isGroundPlane(view.shape, view.pose))
      continue;
    views.push_back(std::move(view));
  }
  return views;
}

}  // namespace largesteps::engine::render
