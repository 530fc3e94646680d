#include "largesteps/engine/render/camera.h"

#include <cmath>
#include <numbers>

namespace largesteps::engine::render {

Matrix4 Camera::viewMatrix() const {
  // Rows of the rotation are the eye's axes in world coordinates: right, up, and backwards
  // (the eye looks down -z).
  const Vector3 back = (position - target).normalized();
  const Vector3 right = up.cross(back).normalized();
  const Vector3 trueUp = back.cross(right);
  Matrix4 view = Matrix4::Identity();
  view.block<1, 3>(0, 0) = right.transpose();
  view.block<1, 3>(1, 0) = trueUp.transpose();
  view.block<1, 3>(2, 0) = back.transpose();
  view(0, 3) = -right.dot(position);
  view(1, 3) = -trueUp.dot(position);
  view(2, 3) = -back.dot(position);
  return view;
}

Matrix4 Camera::projectionMatrix(double aspect) const {
  // The usual OpenGL perspective: x_ndc = f x / (aspect (-z)), y_ndc = f y / (-z) with
  // f = cot(fov / 2), and z_ndc running from -1 at the near plane to +1 at the far plane.
  const double halfAngle = 0.5 * fieldOfViewDegrees * std::numbers::pi / 180.0;
  const double f = 1.0 / std::tan(halfAngle);
  Matrix4 projection = Matrix4::Zero();
  projection(0, 0) = f / aspect;
  projection(1, 1) = f;
  projection(2, 2) = (far + near) / (near - far);
  projection(2, 3) = 2.0 * far * near / (near - far);
  projection(3, 2) = -1.0;
  return projection;
}

std::optional<Eigen::Vector2d> Camera::pixelOf(const Vector3& point, int width, int height) const {
  const Eigen::Vector4d clip =
      projectionMatrix(static_cast<double>(width) / height) * viewMatrix() * point.homogeneous();
  if (clip.w() <= 0.0)
    return std::nullopt;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  if (ndc.z() < -1.0 || ndc.z() > 1.0)
    return std::nullopt;
  // The viewport maps ndc x in [-1, 1] onto [0, width]; ndc y = +1 is the top row, row 0.
  return Eigen::Vector2d(0.5 * (ndc.x() + 1.0) * width, 0.5 * (1.0 - ndc.y()) * height);
}

Camera Camera::following(const Vector3& newTarget) const {
  Camera moved = *this;
  moved.position = newTarget + (position - target);
  moved.target = newTarget;
  return moved;
}

}  // namespace largesteps::engine::render
