#include "largesteps/cloth/constraints.h"

#include <algorithm>
#include <numeric>
#include <sstream>

namespace largesteps::cloth {

Matrix3 ParticleConstraint::constrainedProjector() const {
  switch (kind) {
    case ConstraintKind::Pin:
      return Matrix3::Identity();
    case ConstraintKind::Line:
      return Matrix3::Identity() - axis * axis.transpose();
    case ConstraintKind::Plane:
      return axis * axis.transpose();
  }
  return Matrix3::Identity();
}

void ParticleFilter::apply(Vector& vector) const {
  for (std::size_t k = 0; k < particles.size(); ++k) {
    auto block = particle(vector, particles[k]);
    block = filters[k] * Vector3(block);
  }
}

void buildFilter(const std::vector<ParticleConstraint>& constraints, const Vector& positions,
                 const Vector& velocities, double stepSize, ParticleFilter& filter,
                 Vector& targetVelocityChange) {
  // Kept between calls, so that a step allocates nothing once the constraint count is stable.
  thread_local std::vector<std::size_t> order;
  order.resize(constraints.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return constraints[a].particle < constraints[b].particle;
  });
  filter.particles.clear();
  filter.filters.clear();
  targetVelocityChange.setZero(positions.size());
  for (std::size_t k : order) {
    const ParticleConstraint& constraint = constraints[k];
    const Index p = constraint.particle;
    const Matrix3 constrained = constraint.constrainedProjector();
    const Vector3 anchorThen = constraint.anchor + stepSize * constraint.anchorVelocity;
    const Vector3 targetVelocity = (anchorThen - particle(positions, p)) / stepSize;
    filter.particles.push_back(p);
    filter.filters.push_back(Matrix3::Identity() - constrained);
    particle(targetVelocityChange, p) = constrained * (targetVelocity - particle(velocities, p));
  }
}

std::string validateConstraints(const std::vector<ParticleConstraint>& constraints,
                                Index particleCount) {
  std::vector<bool> used(particleCount, false);
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const ParticleConstraint& c = constraints[k];
    std::ostringstream problem;
    if (c.particle < 0 || c.particle >= particleCount) {
      problem << "constraint " << k << " names particle " << c.particle << ", outside 0.."
              << particleCount - 1;
      return problem.str();
    }
    if (used[c.particle]) {
      problem << "constraint " << k << " is the second on particle " << c.particle;
      return problem.str();
    }
    used[c.particle] = true;
    if (!c.anchor.allFinite() || !c.anchorVelocity.allFinite()) {
      problem << "constraint " << k << " has a non-finite anchor or anchor velocity";
      return problem.str();
    }
    if (c.kind != ConstraintKind::Pin && std::abs(c.axis.norm() - 1.0) > 1e-9) {
      problem << "constraint " << k << " needs a unit axis, got length " << c.axis.norm();
      return problem.str();
    }
  }
  return {};
}

}  // namespace largesteps::cloth
