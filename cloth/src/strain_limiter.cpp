#include "largesteps/cloth/strain_limiter.h"

#include <algorithm>
#include <cmath>

namespace largesteps::cloth {
namespace {

// Below this length (dimensionless) a direction of F has no direction: the triangle has
// collapsed along it, and the limiter cannot tell which way to open it.
constexpr double kDegenerateLength = 1e-12;

Vector3 directionOfF(const TriangleConstants& triangle, const Vector& positions, int axis) {
  Vector3 w = Vector3::Zero();
  const auto& coefficients = axis == 0 ? triangle.dwu : triangle.dwv;
  for (int corner = 0; corner < 3; ++corner)
    w += coefficients[corner] * particle(positions, triangle.particles[corner]);
  return w;
}

// Largest | |w| / rest - 1 | of a state.
double largestStrain(const ClothAsset& asset, const Vector& positions, const double rest[2]) {
  double strain = 0.0;
  for (const TriangleConstants& triangle : asset.triangles()) {
    for (int axis = 0; axis < 2; ++axis)
      strain = std::max(strain,
                        std::abs(directionOfF(triangle, positions, axis).norm() / rest[axis] - 1.0));
  }
  return strain;
}

}  // namespace

StrainLimitResult StrainLimiter::apply(const ClothAsset& asset, const std::vector<double>& masses,
                                       const std::vector<ParticleConstraint>& constraints,
                                       std::size_t firstContact,
                                       const std::vector<char>* freeContacts,
                                       const StrainBounds& bounds,
                                       const StrainLimitSettings& settings, double restU,
                                       double restV, double stepSize, ClothState& candidate,
                                       Vector* moves) {
  StrainLimitResult result;
  if (!bounds.active())
    return result;
  const auto& triangles = asset.triangles();
  const Index n = asset.particleCount();
  Vector& x = candidate.positions;
  const double rest[2] = {restU, restV};
  // A side that is off never binds. The projections aim a tolerance inside each bound, so that
  // sweeps that stop within the tolerance of their aim leave the cloth within the bound itself
  // (aimed at the bound, the cape's frames ended at 10.04% for a bound of 10%).
  const auto aim = [&](double bound) {
    return std::max(0.5 * bound, bound - settings.tolerance);
  };
  const double upper = bounds.maxStretch > 0.0 ? 1.0 + aim(bounds.maxStretch) : HUGE_VAL;
  const double lower = bounds.maxCompression > 0.0 ? 1.0 - aim(bounds.maxCompression) : 0.0;

  // How far a direction lies outside its bounds, relative to its rest length (0: inside).
  const auto excess = [&](double length, int axis) {
    const double stretch = length / rest[axis];
    return stretch > upper ? stretch - upper : stretch < lower ? lower - stretch : 0.0;
  };
  // Which directions are outside at all; most steps end here.
  for (const TriangleConstants& triangle : triangles) {
    for (int axis = 0; axis < 2; ++axis) {
      const double length = directionOfF(triangle, x, axis).norm();
      result.strainBefore = std::max(result.strainBefore, std::abs(length / rest[axis] - 1.0));
      if (excess(length, axis) > settings.tolerance)
        ++result.limitedDirections;
    }
  }
  result.strainAfter = result.strainBefore;
  if (result.limitedDirections == 0)
    return result;

  constrained_.assign(n, 0);
  filter_.resize(n);
  inverseMass_.resize(n);
  for (Index i = 0; i < n; ++i)
    inverseMass_[i] = 1.0 / masses[i];
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const ParticleConstraint& constraint = constraints[k];
    // A contact on a body the cloth pushes: the body goes where the particle is moved.
    if (k >= firstContact && freeContacts != nullptr && k - firstContact < freeContacts->size() &&
        (*freeContacts)[k - firstContact] != 0)
      continue;
    constrained_[constraint.particle] = 1;
    // A contact only ever holds its particle out of the obstacle: the limiter may slide it over
    // the surface, even where friction holds it in the step.
    const Matrix3 held = k >= firstContact ? Matrix3(constraint.axis * constraint.axis.transpose())
                                           : constraint.constrainedProjector();
    filter_[constraint.particle] = Matrix3::Identity() - held;
  }
  before_ = x;
  moved_.assign(n, 1);
  movedBefore_.assign(n, 1);

  // Projects triangle t's directions onto their bounds; returns the largest excess it found.
  const auto project = [&](std::size_t t) {
    const TriangleConstants& triangle = triangles[t];
    bool visit = false;
    for (Index p : triangle.particles)
      visit = visit || moved_[p] || movedBefore_[p];
    if (!visit)
      return 0.0;
    double worst = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
      const Vector3 w = directionOfF(triangle, x, axis);
      const double length = w.norm();
      const double outside = excess(length, axis);
      if (outside == 0.0 || length < kDegenerateLength)
        continue;
      const double bound = rest[axis] * (length > rest[axis] ? upper : lower);
      const Vector3 unit = w / length;
      const auto& coefficients = axis == 0 ? triangle.dwu : triangle.dwv;
      // q = sum_k dw_k^2 W_k w^: how w moves per unit lambda.
      Vector3 q = Vector3::Zero();
      Vector3 share[3];
      for (int corner = 0; corner < 3; ++corner) {
        const Index p = triangle.particles[corner];
        share[corner] = coefficients[corner] * inverseMass_[p] *
                        (constrained_[p] ? Vector3(filter_[p] * unit) : unit);
        q += coefficients[corner] * share[corner];
      }
      const double response = unit.dot(q);
      // A triangle whose corners cannot move along w^ (all pinned) is left as it is.
      if (!(response > 1e-12 * q.norm() + 1e-300))
        continue;
      // Over-relaxed (successive over-relaxation of the projections: a correction goes past the
      // bound by relaxation - 1 of the excess, which measured 3 to 5 times fewer sweeps), but
      // never past the rest length, so a stretched direction is never compressed by it.
      const double restLength = rest[axis];
      const double target = length > restLength
                                ? std::max(restLength, bound - (settings.relaxation - 1.0) *
                                                                   (length - bound))
                                : std::min(restLength, bound + (settings.relaxation - 1.0) *
                                                                   (bound - length));
      const double lambda = (length - target) / response;
      for (int corner = 0; corner < 3; ++corner) {
        if (share[corner].squaredNorm() == 0.0)
          continue;
        const Index p = triangle.particles[corner];
        particle(x, p) -= lambda * share[corner];
        moved_[p] = 1;
      }
      worst = std::max(worst, outside);
    }
    return worst;
  };

  const auto count = static_cast<std::ptrdiff_t>(triangles.size());
  while (result.sweeps < settings.maxSweeps) {
    const bool forward = result.sweeps % 2 == 0;
    movedBefore_.swap(moved_);
    std::fill(moved_.begin(), moved_.end(), 0);
    double worst = 0.0;
    for (std::ptrdiff_t k = 0; k < count; ++k)
      worst = std::max(worst, project(static_cast<std::size_t>(forward ? k : count - 1 - k)));
    ++result.sweeps;
    // `worst` is what the sweep found before correcting: done once it found nothing left.
    if (worst <= settings.tolerance)
      break;
  }
  result.strainAfter = largestStrain(asset, x, rest);
  const double largestBound = std::max(bounds.maxStretch, bounds.maxCompression);
  // The projections aim a tolerance inside the bounds, so sweeps that converged end within
  // them; sweeps that ran out end outside, and that is not kept (the bounds are never traded:
  // with twice the tolerance let through, the cape kept frames at 10.13% for a 10% bound).
  if (result.strainAfter > largestBound * (1.0 + 1e-12)) {
    // The sweeps did not bring the cloth within its bounds: a cloth far outside them as a whole,
    // whose corrections pile up where the constraints fight (next to pins) and leave it
    // distorted elsewhere. Keep what the step gave, and let the stepper judge it (it halves the
    // step, which is what such a violent step needs).
    x = before_;
    result.strainAfter = result.strainBefore;
    result.reverted = true;
    return result;
  }
  // The velocities take the same displacement over the step, so x1 = x0 + h v1 + y still holds.
  const double inverseStep = 1.0 / stepSize;
  for (Index i = 0; i < n; ++i) {
    const Vector3 move = particle(x, i) - particle(before_, i);
    if (moves != nullptr)
      particle(*moves, i) += move;
    result.largestMove = std::max(result.largestMove, move.norm());
    particle(candidate.velocities, i) += inverseStep * move;
  }
  if (constraints.empty())
    keepAngularMomentum(masses, stepSize, candidate);
  return result;
}

void StrainLimiter::keepAngularMomentum(const std::vector<double>& masses, double stepSize,
                                        ClothState& candidate) const {
  // L = sum m x x v before the limiter (positions before_, velocities v - d/h with d the
  // displacement) and after it (x, v). The difference is removed by dv = -omega x (x - c) with
  // I omega = dL (I the inertia tensor about the centre of mass c): a rigid rotation, so the
  // linear momentum stays, and the change of least kinetic energy that does it.
  const auto n = static_cast<Index>(masses.size());
  Vector& x = candidate.positions;
  Vector& v = candidate.velocities;
  double mass = 0.0;
  Vector3 centre = Vector3::Zero();
  for (Index i = 0; i < n; ++i) {
    mass += masses[i];
    centre += masses[i] * particle(x, i);
  }
  centre /= mass;
  Vector3 change = Vector3::Zero();
  Matrix3 inertia = Matrix3::Zero();
  for (Index i = 0; i < n; ++i) {
    const Vector3 position = particle(x, i), velocity = particle(v, i);
    const Vector3 oldPosition = particle(before_, i);
    const Vector3 oldVelocity = velocity - (position - oldPosition) / stepSize;
    change += masses[i] * (position.cross(velocity) - oldPosition.cross(oldVelocity));
    const Vector3 r = position - centre;
    inertia += masses[i] * (r.squaredNorm() * Matrix3::Identity() - r * r.transpose());
  }
  // A cloth collapsed onto a line has no inertia about it: nothing to rotate, leave it.
  const Eigen::LDLT<Matrix3> factor(inertia);
  if (factor.info() != Eigen::Success || !(factor.vectorD().minCoeff() > 1e-12 * inertia.trace()))
    return;
  const Vector3 omega = factor.solve(change);
  for (Index i = 0; i < n; ++i)
    particle(v, i) -= omega.cross(Vector3(particle(x, i) - centre));
}

}  // namespace largesteps::cloth
