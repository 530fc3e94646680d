#pragma once
// The scene tests' own judge of "nothing enters or passes through an obstacle", written apart
// from the solver's collision code (cloth/bullet) so that it can check it: signed distances of
// the shapes as the scene described them (engine::ShapeDescription, not Bullet's shapes), and
// minimum searches over segments and triangles. For a convex solid the signed distance is a
// convex function of position, so along a segment it has one minimum, which a golden-section
// search finds. Over a triangle the search is nested: the minimum over the segments from one
// corner to the points of the opposite edge is unimodal along that edge (seen from the corner,
// each sublevel set of the distance covers one interval of it).
//
// What a frame's checks are (FrameJudge): after every frame, no particle inside a body, no cloth
// triangle through one (a corner or a rod between the particles counts), and no particle whose
// straight path over the frame, relative to the body (its start carried into the body's end
// pose), went through it.

#include <algorithm>
#include <cmath>
#include <vector>

#include "largesteps/cloth/cloth.h"
#include "largesteps/engine/physics_world.h"

namespace largesteps::testing {

using cloth::Vector3;

// Signed distance (m, < 0 inside) of a world point from a body's shape at `pose`. Planes,
// boxes, spheres and capsules (axis along local y); triangle meshes are not judged here.
inline double signedDistance(const engine::ShapeDescription& shape, const engine::Pose& pose,
                             const Vector3& point) {
  const Vector3 local = pose.toLocal(point);
  switch (shape.kind) {
    case engine::ShapeKind::Plane:
      return shape.normal.normalized().dot(local) - shape.offset;
    case engine::ShapeKind::Sphere:
      return local.norm() - shape.radius;
    case engine::ShapeKind::Capsule: {
      const double y = std::clamp(local.y(), -shape.halfHeight, shape.halfHeight);
      return (local - Vector3(0.0, y, 0.0)).norm() - shape.radius;
    }
    case engine::ShapeKind::Box: {
      const Vector3 q = local.cwiseAbs() - shape.halfExtents;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    default:
      return 1e9;
  }
}

// The smallest of a convex function over [0, 1], by golden-section search: 45 steps leave an
// interval of 4e-10.
template <class Function>
double convexMinimum(const Function& f) {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double low = 0.0, high = 1.0;
  double m1 = high - ratio * (high - low), m2 = low + ratio * (high - low);
  double f1 = f(m1), f2 = f(m2);
  for (int k = 0; k < 45; ++k) {
    if (f1 < f2) {
      high = m2;
      m2 = m1;
      f2 = f1;
      m1 = high - ratio * (high - low);
      f1 = f(m1);
    } else {
      low = m1;
      m1 = m2;
      f1 = f2;
      m2 = low + ratio * (high - low);
      f2 = f(m2);
    }
  }
  return std::min({f(0.0), f(1.0), f1, f2});
}

// The smallest signed distance over the segment a b.
inline double segmentDistance(const engine::ShapeDescription& shape, const engine::Pose& pose,
                              const Vector3& a, const Vector3& b) {
  return convexMinimum([&](double s) { return signedDistance(shape, pose, a + s * (b - a)); });
}

// The smallest signed distance over the triangle a b c: over the segments from a to the points
// of b c.
inline double triangleDistance(const engine::ShapeDescription& shape, const engine::Pose& pose,
                               const Vector3& a, const Vector3& b, const Vector3& c) {
  return convexMinimum([&](double t) { return segmentDistance(shape, pose, a, b + t * (c - b)); });
}

// Watches one cloth against every body of the world whose shape it can judge, frame after frame.
class FrameJudge {
 public:
  FrameJudge(const engine::PhysicsWorld& world, const cloth::Cloth& cloth, double depth = 1e-5)
      : world_(world), cloth_(cloth), depth_(depth) {
    for (int body = 0; body < world.bodyCount(); ++body) {
      const engine::ShapeKind type = world.shapeOf(body).kind;
      if (type == engine::ShapeKind::Box || type == engine::ShapeKind::Sphere ||
          type == engine::ShapeKind::Capsule || type == engine::ShapeKind::Plane)
        bodies_.push_back(body);
    }
    remember();
  }

  int particlesInside = 0;    // particle-frames deeper than `depth` inside a body
  int trianglesThrough = 0;   // triangle-frames with a point deeper than `depth` inside a body
  int pathsThrough = 0;       // particle-frames whose frame path went deeper than `depth` in
  double deepest = 0.0;       // m, the deepest of all of these

  // Judges the frame just ended.
  void judge() {
    const cloth::Vector& x = cloth_.state().positions;
    const auto& triangles = cloth_.asset().triangles();
    for (std::size_t k = 0; k < bodies_.size(); ++k) {
      const int body = bodies_[k];
      const engine::ShapeDescription& shape = world_.shapeOf(body);
      const engine::Pose pose = world_.poseOf(body);
      const bool plane = shape.kind == engine::ShapeKind::Plane;
      distance_.resize(static_cast<std::size_t>(cloth_.asset().particleCount()));
      double longest = 0.0;  // m, the longest path over the frame
      for (cloth::Index p = 0; p < cloth_.asset().particleCount(); ++p) {
        const Vector3 end = cloth::particle(x, p);
        const double d = signedDistance(shape, pose, end);
        distance_[static_cast<std::size_t>(p)] = d;
        count(d, particlesInside);
        // The start seen from the body's end pose.
        const Vector3 start = pose.toWorld(poses_[k].toLocal(cloth::particle(previous_, p)));
        longest = std::max(longest, (end - start).norm());
        if (!plane && (end - start).norm() > d) count(segmentDistance(shape, pose, start, end),
                                                      pathsThrough);
      }
      if (plane) continue;  // a triangle through a plane has a particle inside it
      for (const auto& triangle : triangles) {
        const auto& t = triangle.particles;
        const Vector3 a = cloth::particle(x, t[0]), b = cloth::particle(x, t[1]),
                      c = cloth::particle(x, t[2]);
        const double edge = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
        // The distance changes no faster than the position: a triangle whose corners are all
        // farther than its longest edge has no point inside.
        if (std::min({distance_[static_cast<std::size_t>(t[0])], distance_[static_cast<std::size_t>(t[1])],
                      distance_[static_cast<std::size_t>(t[2])]}) > edge)
          continue;
        count(triangleDistance(shape, pose, a, b, c), trianglesThrough);
      }
    }
    remember();
  }

  int total() const { return particlesInside + trianglesThrough + pathsThrough; }

 private:
  void count(double distance, int& counter) {
    if (distance < -depth_) {
      ++counter;
      deepest = std::max(deepest, -distance);
    }
  }

  void remember() {
    previous_ = cloth_.state().positions;
    poses_.clear();
    for (const int body : bodies_) poses_.push_back(world_.poseOf(body));
  }

  const engine::PhysicsWorld& world_;
  const cloth::Cloth& cloth_;
  double depth_;
  std::vector<int> bodies_;
  std::vector<engine::Pose> poses_;  // at the last frame's end
  cloth::Vector previous_;
  std::vector<double> distance_;
};

}  // namespace largesteps::testing
