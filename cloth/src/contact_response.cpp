#include "largesteps/cloth/contact_response.h"

#include <algorithm>

namespace largesteps::cloth {

namespace {

// m/s: below this slip an obstacle spring's friction damper stops growing (the Coulomb bound
// divided by it caps the damping, with the spring's own strong damping).
constexpr double kStickingSpeed = 1e-3;

struct SpringCoefficients {
  double stiffness;  // k, N/m
  double damping;    // c, N s/m
};

SpringCoefficients coefficientsOf(const ContactSpring& spring, const ContactSettings& settings,
                                  double stepSize, const std::vector<double>& masses) {
  const double mass = effectiveMass(spring, masses);
  const double scale =
      spring.obstacle >= 0 ? settings.edgeSpringStiffness : settings.springStiffness;
  const double stiffness =
      spring.stiff ? std::max(scale * mass / (stepSize * stepSize), spring.loadStiffness) : 0.0;
  return {stiffness, settings.springDamping * mass / stepSize};
}

// What a step of `stepSize` asks of a spring whose gap minus rest length is `offset` once the
// position correction has moved its particles (m, negative when closer than the rest): all of
// it, or for a spring on a pushed body no more than maxPushSpeed h (ContactSettings).
double limitedOffset(const ContactSpring& spring, const ContactSettings& settings,
                     double stepSize, double offset) {
  return spring.pushesObstacle ? std::max(offset, -settings.maxPushSpeed * stepSize) : offset;
}

// sum_k w_k n . vector_k
double alongGradient(const ContactSpring& spring, const Vector& vector) {
  double sum = 0.0;
  for (int k = 0; k < spring.count; ++k)
    sum += spring.weights[k] * spring.normal.dot(particle(vector, spring.particles[k]));
  return sum;
}

}  // namespace

double effectiveMass(const ContactSpring& spring, const std::vector<double>& masses) {
  double inverse = 0.0;
  for (int k = 0; k < spring.count; ++k)
    inverse += spring.weights[k] * spring.weights[k] / masses[spring.particles[k]];
  return inverse > 0.0 ? 1.0 / inverse : 0.0;
}

double springResponse(const ContactSpring& spring, const ContactSettings& settings,
                      double stepSize, const std::vector<double>& masses) {
  const auto [k, c] = coefficientsOf(spring, settings, stepSize, masses);
  return stepSize * c + stepSize * stepSize * k;
}

void addContactSprings(const std::vector<ContactSpring>& springs, const ContactSettings& settings,
                       double stepSize, const std::vector<double>& masses, const Vector& velocities,
                       const Vector& correction, BlockSparseMatrix& matrix, Vector& rightHandSide) {
  const double h = stepSize;
  for (const ContactSpring& spring : springs) {
    const auto [k, c] = coefficientsOf(spring, settings, h, masses);
    const double rate = alongGradient(spring, velocities) - spring.obstacleNormalVelocity();
    const double corrected = spring.gap - spring.rest + alongGradient(spring, correction);
    const double displacement =
        h * alongGradient(spring, velocities) - h * spring.obstacleNormalVelocity();
    const double scalar =
        -k * (limitedOffset(spring, settings, h, corrected) + displacement) - c * rate;
    const Matrix3 normalOuter = spring.normal * spring.normal.transpose();
    const double matrixScale = springResponse(spring, settings, h, masses);
    // Coulomb friction of an obstacle spring, as a tangential damper on the contact point's
    // slip: d |slip| <= mu N, and d at most the spring's own strong damping c, so that a slow
    // slip under load is held (it sticks, within the damper's creep) and a fast one slides at the
    // Coulomb bound. Without it a sheet balanced on a 1 mm wire slid off sideways.
    const double coulomb = spring.friction * spring.frictionLoad;  // N
    Matrix3 tangent = Matrix3::Zero();
    Vector3 slip = Vector3::Zero();  // m/s
    double friction = 0.0;           // N s/m
    if (coulomb > 0.0) {
      tangent = Matrix3::Identity() - normalOuter;
      slip = -spring.obstacleVelocity;
      for (int a = 0; a < spring.count; ++a)
        slip += spring.weights[a] * particle(velocities, spring.particles[a]);
      slip = tangent * slip;
      friction = std::min(c, coulomb / std::max(slip.norm(), kStickingSpeed));
    }
    for (int a = 0; a < spring.count; ++a) {
      particle(rightHandSide, spring.particles[a]) += h * scalar * spring.weights[a] * spring.normal;
      if (friction > 0.0)
        particle(rightHandSide, spring.particles[a]) -= (h * spring.weights[a] * friction) * slip;
      for (int b = 0; b < spring.count; ++b) {
        Matrix3 block = (matrixScale * spring.weights[a] * spring.weights[b]) * normalOuter;
        if (friction > 0.0)
          block += (h * friction * spring.weights[a] * spring.weights[b]) * tangent;
        matrix.addExtraBlock(spring.particles[a], spring.particles[b], block);
      }
    }
  }
}

FrictionTerm slidingFriction(const ObstacleContact& contact, double normalForce,
                             const Vector3& slip, const Vector3& direction) {
  FrictionTerm term;
  const double coulomb = contact.friction * normalForce;  // N
  const double speed = slip.norm();
  if (coulomb <= 0.0)
    return term;
  if (speed <= 1e-9) {
    term.force = -coulomb * direction;
    return term;
  }
  const Vector3 along = slip / speed;
  const Matrix3 tangent = Matrix3::Identity() - contact.normal * contact.normal.transpose();
  term.force = -coulomb * along;
  term.damping = (coulomb / speed) * (tangent - along * along.transpose());
  return term;
}

void addFriction(const std::vector<ObstacleContact>& contacts,
                 const std::vector<FrictionTerm>& friction, double stepSize,
                 const Vector& velocities, BlockSparseMatrix& matrix, Vector& rightHandSide) {
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const ObstacleContact& contact = contacts[k];
    const FrictionTerm& term = friction[k];
    const Vector3 relative = particle(velocities, contact.particle) - contact.surfaceVelocity;
    matrix.addExtraBlock(contact.particle, contact.particle, stepSize * term.damping);
    particle(rightHandSide, contact.particle) +=
        stepSize * (term.force - term.damping * relative);
  }
}

double springForceAtEnd(const ContactSpring& spring, const ContactSettings& settings,
                        double stepSize, const std::vector<double>& masses, const Vector& start,
                        const Vector& end, const Vector& endVelocities) {
  const auto [k, c] = coefficientsOf(spring, settings, stepSize, masses);
  // The step moved the particles by h v + y (the paper's section 5.2), so y along the gradient
  // is what is left of their motion once the velocity's part is taken out.
  const double alongVelocity = stepSize * alongGradient(spring, endVelocities);
  const double correction =
      alongGradient(spring, end) - alongGradient(spring, start) - alongVelocity;
  const double offsetAtEnd =
      limitedOffset(spring, settings, stepSize, spring.gap - spring.rest + correction) +
      alongVelocity - stepSize * spring.obstacleNormalVelocity();
  const double rate = alongGradient(spring, endVelocities) - spring.obstacleNormalVelocity();
  const double stretch = std::min(offsetAtEnd, 0.0);
  return -k * stretch - c * rate;
}

}  // namespace largesteps::cloth
