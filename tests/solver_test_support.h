#pragma once
// Shared helpers of the linear-algebra tests (block_matrix_test.cpp, filtered_pcg_test.cpp): the
// constrained backward-Euler system both are checked on, and the constraint violation
// |(I - S_i) dv_i - z_i| of a velocity change.

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/constraints.h"
#include "largesteps/cloth/force_model.h"

namespace largesteps::testing {

inline constexpr double kStepSize = 1.0 / 30.0;

// A, b of one backward-Euler step of a 6 x 6 sheet (1 m, calibrated material, projected
// stiffness) in a random perturbed, moving state under gravity, with a pin, a moving pin, a
// plane and a line constraint.
struct ConstrainedSystem {
  std::shared_ptr<const cloth::ClothAsset> asset;
  cloth::BlockSparseMatrix matrix;
  cloth::Vector rightHandSide;
  std::vector<cloth::ParticleConstraint> constraints;
  cloth::ParticleFilter filter;
  cloth::Vector target;                 // z
  cloth::Vector positions, velocities;  // the state A and b were built at

  Eigen::Index size() const { return 3 * asset->particleCount(); }
};

inline ConstrainedSystem makeConstrainedSystem(unsigned seed) {
  std::mt19937 generator(seed);
  const cloth::ClothMaterial material;
  ConstrainedSystem system;
  system.asset = cloth::ClothAsset::fromMesh(
      cloth::makeGridSheet(6, 1.0, 1.0, cloth::Vector3::Zero(), cloth::Vector3::UnitY()));
  const cloth::ClothAsset& asset = *system.asset;
  const cloth::Index n = asset.particleCount();
  cloth::ForceModel model = cloth::ForceModel::fromMaterial(material);
  model.hessianMode = cloth::HessianMode::PositiveSemidefinite;
  std::vector<double> masses;
  cloth::Vector positions(3 * n), gravity(3 * n);
  for (cloth::Index i = 0; i < n; ++i) {
    masses.push_back(material.density * asset.lumpedAreas()[i]);
    cloth::particle(positions, i) = asset.restPositions()[i];
    cloth::particle(gravity, i) = masses.back() * cloth::Vector3(0.0, 0.0, -9.81);
  }
  positions += uniformVector(generator, 3 * n, -0.02, 0.02);
  const cloth::Vector velocities = uniformVector(generator, 3 * n, -0.3, 0.3);

  const cloth::SystemCoefficients coefficients =
      cloth::SystemCoefficients::backwardEuler(kStepSize);
  cloth::ElementBuffers buffers;
  buffers.resize(asset);
  cloth::evaluateElements(asset, model, positions, velocities, kStepSize * velocities, coefficients,
                          buffers);
  system.matrix = cloth::BlockSparseMatrix(asset.pattern());
  cloth::assembleSystem(asset, buffers, coefficients, masses, gravity, &system.matrix,
                        system.rightHandSide);

  auto constraint = [&](cloth::Index p, cloth::ConstraintKind kind, const cloth::Vector3& axis,
                        const cloth::Vector3& offset, const cloth::Vector3& anchorVelocity) {
    return cloth::ParticleConstraint{
        p, kind, axis, cloth::Vector3(cloth::particle(positions, p)) + offset, anchorVelocity};
  };
  // Listed out of particle order on purpose: buildFilter sorts them.
  system.constraints = {
      constraint(30, cloth::ConstraintKind::Line, randomUnitVector(generator),
                 uniformVector(generator, 3, -0.02, 0.02), cloth::Vector3::Zero()),
      constraint(0, cloth::ConstraintKind::Pin, cloth::Vector3::UnitZ(),
                 cloth::Vector3(0.01, 0.0, 0.0), cloth::Vector3(0.0, 0.0, 0.2)),
      constraint(5, cloth::ConstraintKind::Plane, randomUnitVector(generator),
                 uniformVector(generator, 3, -0.02, 0.02), cloth::Vector3(0.1, 0.0, 0.0)),
      constraint(35, cloth::ConstraintKind::Pin, cloth::Vector3::UnitZ(), cloth::Vector3::Zero(),
                 cloth::Vector3::Zero())};
  REQUIRE(cloth::validateConstraints(system.constraints, n).empty());
  cloth::buildFilter(system.constraints, positions, velocities, kStepSize, system.filter,
                     system.target);
  system.positions = positions;
  system.velocities = velocities;
  return system;
}

// Largest |(I - S_i) dv_i - z_i| over the constrained particles.
inline double constraintViolation(const ConstrainedSystem& system,
                                  const cloth::Vector& velocityChange) {
  double worst = 0.0;
  for (std::size_t k = 0; k < system.filter.particles.size(); ++k) {
    const cloth::Index p = system.filter.particles[k];
    const cloth::Matrix3 constrained = cloth::Matrix3::Identity() - system.filter.filters[k];
    worst = std::max(worst, (constrained * cloth::particle(velocityChange, p) -
                             cloth::particle(system.target, p))
                                .norm());
  }
  return worst;
}

// A positive definite matrix of the pattern with no physics in it: a graph Laplacian of random
// rank-one couplings k n n^T (k in [0.5, 2]) on every pattern entry, plus 0.01 I on the
// diagonal. Enough for tests of bit-identity and of the smoother's arithmetic.
inline void fillRandomLaplacian(cloth::BlockSparseMatrix& matrix, std::mt19937& generator) {
  const cloth::BlockSparsityPattern& pattern = matrix.pattern();
  for (cloth::Index i = 0; i < pattern.rows; ++i) {
    for (cloth::Index slot = pattern.rowStart[i]; slot < pattern.rowStart[i + 1]; ++slot) {
      const cloth::Index j = pattern.columns[slot];
      if (j == i)
        matrix.block(slot) += 0.01 * cloth::Matrix3::Identity();
      if (j <= i)
        continue;
      const cloth::Vector3 normal = randomUnitVector(generator);
      const cloth::Matrix3 coupling = uniform(generator, 0.5, 2.0) * normal * normal.transpose();
      matrix.addExtraBlock(i, i, coupling);  // all in the pattern: accumulated into its slots
      matrix.addExtraBlock(j, j, coupling);
      matrix.addExtraBlock(i, j, -coupling);
      matrix.addExtraBlock(j, i, -coupling);
    }
  }
}

// Off-pattern symmetric springs k n n^T between the given pairs and `randomCount` random pairs
// of particles that share no element, with k a multiple of A's largest diagonal entry.
inline void addContactSprings(cloth::BlockSparseMatrix& matrix, double stiffnessFactor,
                       std::vector<std::pair<cloth::Index, cloth::Index>> pairs, int randomCount,
                       std::mt19937& generator) {
  double largestDiagonal = 0.0;
  for (cloth::Index i = 0; i < matrix.rows(); ++i) {
    largestDiagonal = std::max(largestDiagonal, matrix.diagonalBlock(i).diagonal().maxCoeff());
  }
  std::uniform_int_distribution<cloth::Index> pick(0, matrix.rows() - 1);
  for (const std::size_t total = pairs.size() + randomCount; pairs.size() < total;) {
    const cloth::Index i = pick(generator), j = pick(generator);
    if (matrix.pattern().findSlot(i, j) < 0)
      pairs.emplace_back(i, j);
  }
  for (const auto& [i, j] : pairs) {
    REQUIRE(matrix.pattern().findSlot(i, j) < 0);
    const cloth::Vector3 normal = randomUnitVector(generator);
    const cloth::Matrix3 spring = stiffnessFactor * largestDiagonal * normal * normal.transpose();
    matrix.addExtraBlock(i, i, spring);  // lands in the diagonal slot
    matrix.addExtraBlock(j, j, spring);
    matrix.addExtraBlock(i, j, -spring);
    matrix.addExtraBlock(j, i, -spring);
  }
}

}  // namespace largesteps::testing
