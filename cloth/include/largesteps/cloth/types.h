#pragma once
// Fixed-size linear algebra types used throughout the cloth solver, defined once.
// Positions and velocities are flat arrays of Vector3 indexed by particle (never pointers).

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace largesteps::cloth {

using Index = std::int32_t;

using Vector2 = Eigen::Vector2d;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector9 = Eigen::Matrix<double, 9, 1>;
using Vector12 = Eigen::Matrix<double, 12, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;
using Matrix12 = Eigen::Matrix<double, 12, 12>;

// One 3-vector per particle, for meshes handed in by users.
using ParticleVectors = std::vector<Vector3>;

// State-sized vectors are flat, 3 entries per particle (x0, y0, z0, x1, ...): positions (m),
// velocities (m/s), forces (N), velocity changes. Particle i occupies entries 3i .. 3i+2.
using Vector = Eigen::VectorXd;

inline auto particle(Vector& vector, Index i) {
  return vector.segment<3>(3 * i);
}
inline auto particle(const Vector& vector, Index i) {
  return vector.segment<3>(3 * i);
}

}  // namespace largesteps::cloth
