#pragma once
// A pinhole camera for the renderer, in OpenGL's conventions: the eye looks down its own -z,
// +y is up on the screen, and the projection maps the view volume onto the cube [-1, 1]^3
// (normalised device coordinates, z = -1 at the near plane). Lengths are m, angles degrees.

#include <Eigen/Dense>
#include <optional>

#include "largesteps/cloth/types.h"

namespace largesteps::engine::render {

using cloth::Vector3;
using Matrix4 = Eigen::Matrix4d;

struct Camera {
  Vector3 position = Vector3(0.0, 1.5, 4.0);
  Vector3 target = Vector3(0.0, 0.5, 0.0);  // the point at the image centre
  Vector3 up = Vector3::UnitY();            // need not be unit, must not be along the view
  double fieldOfViewDegrees = 40.0;         // vertical, between the top and bottom edges
  double near = 0.05;                       // m, > 0
  double far = 100.0;                       // m, > near

  // World to eye: a rigid transform, the eye at the origin looking down -z.
  Matrix4 viewMatrix() const;
  // Eye to clip space for an image of that width / height (the field of view is vertical, so a
  // wider image sees more to the sides and the same height).
  Matrix4 projectionMatrix(double aspect) const;

  // The pixel a world point lands on in a width x height image: x to the right and y downwards
  // from the top-left corner, pixel (i, j) covering [i, i + 1) x [j, j + 1). Empty when the
  // point is behind the eye or outside the near and far planes (off-screen points still get
  // their coordinates, outside the image).
  std::optional<Eigen::Vector2d> pixelOf(const Vector3& point, int width, int height) const;

  // The camera following a moving point: the same offset from the target, the target at
  // `newTarget`. Following a body is camera.following(world.poseOf(body).position) each frame,
  // starting from a camera whose target is on the body.
  Camera following(const Vector3& newTarget) const;
};

}  // namespace largesteps::engine::render
