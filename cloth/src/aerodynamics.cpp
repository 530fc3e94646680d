#include "largesteps/cloth/aerodynamics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace largesteps::cloth {

namespace {

constexpr double kTwoPi = 6.283185307179586;

// One travelling wave of the wind field: its amplitude, its wavenumbers along the wind and
// across it in units of 1 / gustLength, and its frequency in the frame moving with the wind in
// units of 1 / gustPeriod. The ratios are square roots of non-squares and the golden and plastic
// numbers, so no two waves share a period and the sum never repeats exactly.
struct Wave {
  double amplitude;
  double along;    // cycles per gustLength along the wind
  double across1;  // cycles per gustLength along e1
  double across2;  // cycles per gustLength along e2
  double rate;     // cycles per gustPeriod
};

// The gusts (along the wind): amplitudes summing to 1, so |g| <= 1.
constexpr Wave kGustWaves[] = {
    {0.5, 1.0, 0.0, 0.0, 1.0},
    {0.3, 1.6180339887498949, 0.0, 0.0, 0.7548776662466927},
    {0.2, 2.4142135623730951, 0.0, 0.0, 1.3247179572447460},
};
// The two cross-wind components: three to five times shorter and faster than the gusts, and
// varying across the wind as well, so neighbouring parts of a cloth are pushed differently.
constexpr Wave kCrossWaves1[] = {
    {0.6, 3.3166247903554, 0.0, 1.7320508075688772, 2.6457513110645906},
    {0.4, 4.7958315233127, 1.4142135623730951, 0.0, 4.3588989435406736},
};
constexpr Wave kCrossWaves2[] = {
    {0.6, 3.6055512754640, 2.2360679774997897, 0.0, 3.1622776601683795},
    {0.4, 5.1961524227066, 0.0, 2.4494897427831781, 4.1231056256176606},
};

// A phase in [0, 2 pi) for wave `term` of the field with `seed`: the splitmix64 finaliser of
// the pair, integer arithmetic only, so the same on every platform.
double phaseOf(int seed, int term) {
  std::uint64_t z = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(seed)) << 8) +
                    static_cast<std::uint64_t>(term) + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return kTwoPi * static_cast<double>(z >> 11) * 0x1.0p-53;
}

// Sum of `waves` at coordinates (s along the wind, c1, c2 across it) in metres, time t in s.
template <std::size_t count>
double sumWaves(const Wave (&waves)[count], int seed, int firstTerm, double along, double across1,
                double across2, double time, double inverseLength, double inversePeriod) {
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Wave& wave = waves[i];
    const double cycles =
        inverseLength * (wave.along * along + wave.across1 * across1 + wave.across2 * across2) -
        inversePeriod * wave.rate * time;
    sum +=
        wave.amplitude * std::sin(kTwoPi * cycles + phaseOf(seed, firstTerm + static_cast<int>(i)));
  }
  return sum;
}

}  // namespace

Vector3 windAt(const AirSettings& air, const Vector3& position, double time) {
  const double speed = air.windVelocity.norm();
  if (!(speed > 0.0) || (air.gustStrength == 0.0 && air.turbulence == 0.0)) {
    return air.windVelocity;
  }
  const Vector3 direction = air.windVelocity / speed;
  // A fixed pair across the wind: horizontal and (nearly) vertical for a horizontal wind.
  const Vector3 helper =
      std::abs(direction.y()) < 0.9 ? Vector3(0.0, 1.0, 0.0) : Vector3(1.0, 0.0, 0.0);
  const Vector3 across1 = helper.cross(direction).normalized();
  const Vector3 across2 = direction.cross(across1);

  const double inverseLength = air.gustLength > 0.0 ? 1.0 / air.gustLength : 0.0;
  const double inversePeriod = air.gustPeriod > 0.0 ? 1.0 / air.gustPeriod : 0.0;
  // The coordinate carried downwind with the mean wind.
  const double along = position.dot(direction) - speed * time;
  const double c1 = position.dot(across1), c2 = position.dot(across2);

  double speedFactor = 1.0;
  if (air.gustStrength != 0.0) {
    const double gust =
        sumWaves(kGustWaves, air.seed, 0, along, c1, c2, time, inverseLength, inversePeriod);
    // Never blowing against the mean direction: a gust can stop the wind, not reverse it.
    speedFactor = std::max(0.0, 1.0 + air.gustStrength * gust);
  }
  Vector3 wind = (speed * speedFactor) * direction;
  if (air.turbulence != 0.0) {
    const double cross1 =
        sumWaves(kCrossWaves1, air.seed, 8, along, c1, c2, time, inverseLength, inversePeriod);
    const double cross2 =
        sumWaves(kCrossWaves2, air.seed, 16, along, c1, c2, time, inverseLength, inversePeriod);
    wind += (air.turbulence * speed) * (cross1 * across1 + cross2 * across2);
  }
  return wind;
}

TriangleAirForce triangleAirForce(const AirSettings& air, const Vector3& x0, const Vector3& x1,
                                  const Vector3& x2, const Vector3& relativeWind) {
  TriangleAirForce force;
  const Vector3 areaNormal = (x1 - x0).cross(x2 - x0);  // 2 A n
  const double twiceArea = areaNormal.norm();
  if (!(twiceArea > 0.0))
    return force;
  const Vector3 normal = areaNormal / twiceArea;
  const double area = 0.5 * twiceArea;
  const double pressureScale = 0.5 * air.density * area;  // kg/m: 1/2 rho A
  const double normalSpeed = relativeWind.dot(normal);    // u, m/s

  // f = 1/2 rho C_d A |u| u n, and -df/dvbar = 1/2 rho C_d A 2 |u| n n^T.
  const double dragScale = pressureScale * air.dragCoefficient;
  force.drag = (dragScale * std::abs(normalSpeed) * normalSpeed) * normal;
  force.dragDamping = (2.0 * dragScale * std::abs(normalSpeed)) * (normal * normal.transpose());

  // f = 1/2 rho C_l A (u / |r|) (|r|^2 n - u r): the part of u n across r, scaled by |r| u.
  const double relativeSpeed = relativeWind.norm();
  if (relativeSpeed > 0.0) {
    const double liftScale = pressureScale * air.liftCoefficient * normalSpeed / relativeSpeed;
    force.lift = liftScale * (relativeSpeed * relativeSpeed * normal - normalSpeed * relativeWind);
  }
  return force;
}

void addAirTerms(const ClothAsset& asset, const AirSettings& air, const Vector& positions,
                 const Vector& velocities, double time, const SystemCoefficients& coefficients,
                 BlockSparseMatrix* matrix, Vector& rightHandSide) {
  const bool withMatrix = matrix != nullptr && coefficients.dampingScale != 0.0;
  for (const TriangleConstants& triangle : asset.triangles()) {
    const Vector3 x0 = particle(positions, triangle.particles[0]);
    const Vector3 x1 = particle(positions, triangle.particles[1]);
    const Vector3 x2 = particle(positions, triangle.particles[2]);
    const Vector3 meanVelocity =
        (particle(velocities, triangle.particles[0]) + particle(velocities, triangle.particles[1]) +
         particle(velocities, triangle.particles[2])) /
        3.0;
    const Vector3 centroid = (x0 + x1 + x2) / 3.0;
    const Vector3 relativeWind = windAt(air, centroid, time) - meanVelocity;
    const TriangleAirForce force = triangleAirForce(air, x0, x1, x2, relativeWind);

    const Vector3 perCorner = (coefficients.forceScale / 3.0) * (force.drag + force.lift);
    for (int a = 0; a < 3; ++a)
      particle(rightHandSide, triangle.particles[a]) += perCorner;
    if (!withMatrix)
      continue;
    // -df_i/dv_j = (1/3 of the force) (1/3 of the velocity) dragDamping, every corner pair.
    const Matrix3 block = (coefficients.dampingScale / 9.0) * force.dragDamping;
    for (int slot = 0; slot < 9; ++slot)
      matrix->block(triangle.slots[slot]) += block;
  }
}

}  // namespace largesteps::cloth
