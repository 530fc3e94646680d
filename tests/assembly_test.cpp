// Checks of the assembled system on small sheets (../shared/docs/method.md sections 2 and 7):
// the assembled force against finite differences of internalEnergy, the assembled stiffness
// against finite differences of the force, symmetry and definiteness of A, the right-hand side
// with its correction term, non-grid meshes, and the resolution independence of the energies.

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "finite_difference.h"
#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"

using namespace largesteps::cloth;
using largesteps::testing::compareGradient;
using largesteps::testing::compareJacobian;
using largesteps::testing::relativeDifference;
using largesteps::testing::smallestEigenvalueRatio;
using largesteps::testing::uniformVector;

namespace {

struct Sheet {
  std::shared_ptr<const ClothAsset> asset;
  ForceModel model;
  std::vector<double> masses;  // density x lumped area, kg

  Eigen::Index size() const { return 3 * asset->particleCount(); }
};

Sheet makeSheet(const TriangleMesh& mesh, const ClothMaterial& material, HessianMode mode) {
  Sheet sheet{ClothAsset::fromMesh(mesh), ForceModel::fromMaterial(material), {}};
  sheet.model.hessianMode = mode;
  for (double area : sheet.asset->lumpedAreas())
    sheet.masses.push_back(material.density * area);
  return sheet;
}

TriangleMesh unitSheet(int resolution) {
  return makeGridSheet(resolution, 1.0, 1.0, Vector3::Zero(), Vector3::UnitY());
}

Vector restPositions(const Sheet& sheet) {
  Vector positions(sheet.size());
  for (Index i = 0; i < sheet.asset->particleCount(); ++i) {
    particle(positions, i) = sheet.asset->restPositions()[i];
  }
  return positions;
}

ClothMaterial undampedMaterial() {
  ClothMaterial material;
  material.stretchDampingRatio = material.shearDampingRatio = material.bendDampingRatio = 0.0;
  return material;
}

ClothMaterial bendOnlyMaterial() {
  ClothMaterial material = undampedMaterial();
  material.stretchStiffness = material.shearStiffness = 0.0;
  material.bendStiffness = 1.0;
  return material;
}

struct System {
  Eigen::MatrixXd matrix;  // A, dense
  Vector rightHandSide;    // b
};

// evaluateElements + assembleSystem, A returned dense.
System assemble(const Sheet& sheet, const Vector& positions, const Vector& velocities,
                const Vector& correction, const SystemCoefficients& coefficients,
                const Vector& externalForce) {
  ElementBuffers buffers;
  buffers.resize(*sheet.asset);
  evaluateElements(*sheet.asset, sheet.model, positions, velocities, correction, coefficients,
                   buffers);
  BlockSparseMatrix matrix(sheet.asset->pattern());
  System system;
  assembleSystem(*sheet.asset, buffers, coefficients, sheet.masses, externalForce, &matrix,
                 system.rightHandSide);
  system.matrix = matrix.toDense();
  return system;
}

// The internal force alone: b with forcesOnly coefficients and no external force.
Vector internalForce(const Sheet& sheet, const Vector& positions, const Vector& velocities) {
  ElementBuffers buffers;
  buffers.resize(*sheet.asset);
  evaluateElements(*sheet.asset, sheet.model, positions, velocities, Vector(),
                   SystemCoefficients::forcesOnly(), buffers);
  Vector force;
  assembleSystem(*sheet.asset, buffers, SystemCoefficients::forcesOnly(), sheet.masses,
                 Vector::Zero(sheet.size()), nullptr, force);
  return force;
}

// K = -df/dx as assembled (coefficients {0, 0, 1, 0, 0}).
Eigen::MatrixXd stiffnessMatrix(const Sheet& sheet, const Vector& positions,
                                const Vector& velocities) {
  return assemble(sheet, positions, velocities, Vector(), {0.0, 0.0, 1.0, 0.0, 0.0},
                  Vector::Zero(sheet.size()))
      .matrix;
}

void checkForceIsMinusEnergyGradient(const Sheet& sheet, const Vector& positions) {
  const Vector still = Vector::Zero(sheet.size());
  auto energy = [&](const Eigen::VectorXd& x) {
    return internalEnergy(*sheet.asset, sheet.model, x);
  };
  const Vector force = internalForce(sheet, positions, still);
  CHECK(force.norm() > 0.0);
  CHECK_JACOBIAN_CLOSE(compareGradient(energy, positions, -force), 1e-6);
}

// Edges used by two triangles, counted independently of ClothAsset.
std::size_t interiorEdgeCount(const TriangleMesh& mesh) {
  std::map<std::pair<Index, Index>, int> uses;
  for (const auto& triangle : mesh.triangles) {
    for (int corner = 0; corner < 3; ++corner) {
      ++uses[std::minmax(triangle[corner], triangle[(corner + 1) % 3])];
    }
  }
  std::size_t interior = 0;
  for (const auto& [edge, count] : uses)
    interior += count == 2 ? 1 : 0;
  return interior;
}

}  // namespace

TEST_CASE("assembled force is minus the gradient of the internal energy", "[assembly]") {
  for (unsigned seed = 1; seed <= 2; ++seed) {
    std::mt19937 generator(seed);
    SECTION("calibrated material, seed " + std::to_string(seed)) {
      const Sheet sheet = makeSheet(unitSheet(5), undampedMaterial(), HessianMode::Exact);
      const Vector positions =
          restPositions(sheet) + uniformVector(generator, sheet.size(), -0.03, 0.03);
      checkForceIsMinusEnergyGradient(sheet, positions);
    }
    SECTION("bending only, crumpled, seed " + std::to_string(seed)) {
      const Sheet sheet = makeSheet(unitSheet(5), bendOnlyMaterial(), HessianMode::Exact);
      const Vector positions =
          restPositions(sheet) + uniformVector(generator, sheet.size(), -0.08, 0.08);
      checkForceIsMinusEnergyGradient(sheet, positions);
    }
  }
}

TEST_CASE("assembled exact stiffness is minus the Jacobian of the assembled force", "[assembly]") {
  std::mt19937 generator(3);
  SECTION("stretch and shear, no bending: exact") {
    ClothMaterial material = undampedMaterial();
    material.bendStiffness = 0.0;
    const Sheet sheet = makeSheet(unitSheet(5), material, HessianMode::Exact);
    // Compressed by 10% and crumpled, so both the stretch and the shear second-derivative
    // terms are active.
    const Vector positions =
        0.9 * restPositions(sheet) + uniformVector(generator, sheet.size(), -0.03, 0.03);
    const Vector velocities = Vector::Zero(sheet.size());
    auto minusForce = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return -internalForce(sheet, x, velocities);
    };
    CHECK_JACOBIAN_CLOSE(
        compareJacobian(minusForce, positions, stiffnessMatrix(sheet, positions, velocities)),
        1e-6);
  }
  SECTION("bending only, nearly flat: Gauss-Newton, close") {
    const Sheet sheet = makeSheet(unitSheet(5), bendOnlyMaterial(), HessianMode::Exact);
    // Out-of-plane noise of 1 mm on a 0.25 m spacing: angles of a few milliradians, and the
    // dropped term s k theta d2theta/dx2 is that much smaller than s k g g^T.
    Vector positions = restPositions(sheet);
    for (Index i = 0; i < sheet.asset->particleCount(); ++i) {
      positions(3 * i + 2) += largesteps::testing::uniform(generator, -1e-3, 1e-3);
    }
    const Vector velocities = Vector::Zero(sheet.size());
    auto minusForce = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return -internalForce(sheet, x, velocities);
    };
    const auto comparison =
        compareJacobian(minusForce, positions, stiffnessMatrix(sheet, positions, velocities));
    CHECK_JACOBIAN_CLOSE(comparison, 1e-2);
    // Not exact: the dropped term is visible, so this really compares Gauss-Newton.
    CHECK(comparison.relativeError > 1e-5);
  }
}

TEST_CASE("backward-Euler matrix is symmetric and positive definite after projection",
          "[assembly][projection]") {
  std::mt19937 generator(4);
  const ClothMaterial material;  // calibrated, damped
  const Sheet sheet = makeSheet(unitSheet(6), material, HessianMode::PositiveSemidefinite);
  Sheet exactSheet = sheet;
  exactSheet.model.hessianMode = HessianMode::Exact;
  // Crumpled and compressed to 70%, moving: the exact stiffness is indefinite here.
  const Vector positions =
      0.7 * restPositions(sheet) + uniformVector(generator, sheet.size(), -0.05, 0.05);
  const Vector velocities = uniformVector(generator, sheet.size(), -0.5, 0.5);
  const double h = 1.0 / 30.0;
  const Eigen::MatrixXd matrix =
      assemble(sheet, positions, velocities, h * velocities, SystemCoefficients::backwardEuler(h),
               Vector::Zero(sheet.size()))
          .matrix;
  CHECK(relativeDifference(matrix, matrix.transpose()) < 1e-14);
  CHECK(smallestEigenvalueRatio(matrix) > 0.0);
  const Eigen::MatrixXd stiffness = stiffnessMatrix(sheet, positions, velocities);
  CHECK(smallestEigenvalueRatio(stiffness) >= -1e-9);
  const Eigen::MatrixXd exactStiffness = stiffnessMatrix(exactSheet, positions, velocities);
  CHECK(smallestEigenvalueRatio(exactStiffness) < -1e-6);
}

TEST_CASE("internal forces have zero sum and zero net torque", "[assembly][invariants]") {
  std::mt19937 generator(5);
  const Sheet sheet = makeSheet(unitSheet(6), ClothMaterial{}, HessianMode::PositiveSemidefinite);
  const Vector positions =
      restPositions(sheet) + uniformVector(generator, sheet.size(), -0.05, 0.05);
  const Vector velocities = uniformVector(generator, sheet.size(), -1.0, 1.0);
  const Vector force = internalForce(sheet, positions, velocities);
  Vector3 net = Vector3::Zero(), torque = Vector3::Zero();
  double largest = 0.0;
  for (Index i = 0; i < sheet.asset->particleCount(); ++i) {
    net += particle(force, i);
    torque += Vector3(particle(positions, i)).cross(Vector3(particle(force, i)));
    largest = std::max(largest, particle(force, i).norm());
  }
  CHECK(largest > 0.0);
  CHECK(net.norm() < 1e-12 * largest);
  CHECK(torque.norm() < 1e-12 * largest * 1.5);  // lever arms up to ~1.5 m
}

TEST_CASE("A = M + h D + h^2 K and b = h (f0 - K (h v0 + y))", "[assembly]") {
  std::mt19937 generator(6);
  const Sheet sheet = makeSheet(unitSheet(5), ClothMaterial{}, HessianMode::PositiveSemidefinite);
  const Vector positions =
      restPositions(sheet) + uniformVector(generator, sheet.size(), -0.04, 0.04);
  const Vector velocities = uniformVector(generator, sheet.size(), -1.0, 1.0);
  const Vector positionCorrection = uniformVector(generator, sheet.size(), -0.01, 0.01);
  const Vector externalForce = uniformVector(generator, sheet.size(), -0.1, 0.1);
  const double h = 1.0 / 30.0;
  const Vector correction = h * velocities + positionCorrection;  // w = h v0 + y
  const System system = assemble(sheet, positions, velocities, correction,
                                 SystemCoefficients::backwardEuler(h), externalForce);

  // The same pieces built separately: f0 from forcesOnly, K and D from unit coefficients.
  const Vector internal = internalForce(sheet, positions, velocities);
  const Eigen::MatrixXd stiffness = stiffnessMatrix(sheet, positions, velocities);
  const Eigen::MatrixXd damping = assemble(sheet, positions, velocities, Vector(),
                                           {0.0, 1.0, 0.0, 0.0, 0.0}, Vector::Zero(sheet.size()))
                                      .matrix;
  Eigen::MatrixXd mass = Eigen::MatrixXd::Zero(sheet.size(), sheet.size());
  for (Index i = 0; i < sheet.asset->particleCount(); ++i) {
    mass.block<3, 3>(3 * i, 3 * i) = sheet.masses[i] * Matrix3::Identity();
  }
  const Vector expectedRightHandSide = h * (internal + externalForce - stiffness * correction);
  CHECK(relativeDifference(system.rightHandSide, expectedRightHandSide) < 1e-12);
  CHECK(relativeDifference(system.matrix, mass + h * damping + h * h * stiffness) < 1e-12);
  // The correction term matters at this size: leaving it out is a visible change.
  CHECK(relativeDifference(h * (internal + externalForce), expectedRightHandSide) > 1e-3);
}

TEST_CASE("assembly equals the dense sum of the reference element terms", "[assembly][kernel]") {
  // The solver's kernels (membrane_element.h, evaluateBendElements) and the scatter with corner
  // 0's blocks derived from the others, against A and b built densely from StretchEnergy,
  // ShearEnergy and BendEnergy::evaluate, element by element.
  for (const HessianMode mode : {HessianMode::Exact, HessianMode::PositiveSemidefinite}) {
    INFO((mode == HessianMode::Exact ? "exact" : "projected"));
    std::mt19937 generator(12);
    ClothMaterial material;
    material.bendStiffness = 0.05;  // large enough to weigh in the comparison
    const Sheet sheet = makeSheet(unitSheet(5), material, mode);
    const ClothAsset& asset = *sheet.asset;
    const Vector positions =
        0.85 * restPositions(sheet) + uniformVector(generator, sheet.size(), -0.04, 0.04);
    const Vector velocities = uniformVector(generator, sheet.size(), -0.5, 0.5);
    const Vector correction = uniformVector(generator, sheet.size(), -0.02, 0.02);
    const Vector externalForce = uniformVector(generator, sheet.size(), -0.1, 0.1);
    const double h = 1.0 / 30.0;
    const SystemCoefficients coefficients = SystemCoefficients::backwardEuler(h);
    const System system =
        assemble(sheet, positions, velocities, correction, coefficients, externalForce);

    const Eigen::Index size = sheet.size();
    Eigen::MatrixXd stiffness = Eigen::MatrixXd::Zero(size, size);
    Eigen::MatrixXd damping = Eigen::MatrixXd::Zero(size, size);
    Vector force = externalForce;
    for (const TriangleConstants& triangle : asset.triangles()) {
      Eigen::Matrix<double, 6, 9> map = Eigen::Matrix<double, 6, 9>::Zero();
      Eigen::Matrix<double, 9, Eigen::Dynamic> scatter = Eigen::MatrixXd::Zero(9, size);
      for (int k = 0; k < 3; ++k) {
        map.block<3, 3>(0, 3 * k) = triangle.dwu[k] * Matrix3::Identity();
        map.block<3, 3>(3, 3 * k) = triangle.dwv[k] * Matrix3::Identity();
        scatter.block<3, 3>(3 * k, 3 * triangle.particles[k]) = Matrix3::Identity();
      }
      const TriangleDeformation deformation = triangleDeformation(triangle, positions, velocities);
      MembraneResponse response = sheet.model.stretch.evaluate(deformation, triangle.restArea, mode);
      response += sheet.model.shear.evaluate(deformation, triangle.restArea, mode);
      stiffness += scatter.transpose() * (map.transpose() * response.stiffness * map) * scatter;
      damping += scatter.transpose() * (map.transpose() * response.damping * map) * scatter;
      force -= scatter.transpose() *
               (map.transpose() * (response.elasticStress + response.dampingStress));
    }
    for (const BendConstants& bend : asset.bends()) {
      Eigen::Matrix<double, 12, Eigen::Dynamic> scatter = Eigen::MatrixXd::Zero(12, size);
      for (int k = 0; k < 4; ++k) {
        scatter.block<3, 3>(3 * k, 3 * bend.particles[k]) = Matrix3::Identity();
      }
      const BendResponse response = sheet.model.bend.evaluate(
          scatter * positions, scatter * velocities, bend.energyScale, bend.restAngle);
      const Matrix12 outer = response.angleGradient * response.angleGradient.transpose();
      stiffness += scatter.transpose() * (response.stiffnessScale * outer) * scatter;
      damping += scatter.transpose() * (response.dampingScale * outer) * scatter;
      force += scatter.transpose() * response.force;
    }
    Eigen::MatrixXd expectedMatrix = h * damping + h * h * stiffness;
    for (Index i = 0; i < asset.particleCount(); ++i) {
      expectedMatrix.block<3, 3>(3 * i, 3 * i) += sheet.masses[i] * Matrix3::Identity();
    }
    const Vector expectedRightHandSide = h * (force - stiffness * correction);
    CHECK(relativeDifference(system.matrix, expectedMatrix) < 1e-12);
    CHECK(relativeDifference(system.rightHandSide, expectedRightHandSide) < 1e-12);
    // Block (b, a) is added as the transpose of block (a, b): symmetric to the last bit.
    CHECK(system.matrix == system.matrix.transpose());
  }
}

TEST_CASE("non-grid meshes: masses, bending stencils and forces", "[assembly][mesh]") {
  std::mt19937 generator(7);
  ClothMaterial material = undampedMaterial();
  material.bendStiffness = 1.0;  // large enough for the bend force to show in the check
  SECTION("hexagon fan") {
    const double radius = 0.4;
    TriangleMesh mesh;
    std::vector<Vector2> layout{Vector2::Zero()};
    for (int k = 0; k < 6; ++k) {
      const double angle = k * std::numbers::pi / 3.0;
      layout.emplace_back(radius * std::cos(angle), radius * std::sin(angle));
    }
    for (const Vector2& point : layout)
      mesh.positions.emplace_back(point.x(), point.y(), 0.0);
    for (Index k = 1; k <= 6; ++k) {
      const Index next = k % 6 + 1;
      mesh.triangles.push_back({0, k, next});
      mesh.restCoordinates.push_back({layout[0], layout[k], layout[next]});
    }
    REQUIRE(validateMesh(mesh).empty());
    const Sheet sheet = makeSheet(mesh, material, HessianMode::Exact);
    const double area = 1.5 * std::sqrt(3.0) * radius * radius;
    double totalMass = 0.0;
    for (double mass : sheet.masses)
      totalMass += mass;
    CHECK(totalMass == Approx(material.density * area).epsilon(1e-12));
    CHECK(sheet.asset->bends().size() == 6);
    CHECK(sheet.asset->bends().size() == interiorEdgeCount(mesh));
    checkForceIsMinusEnergyGradient(
        sheet, restPositions(sheet) + uniformVector(generator, sheet.size(), -0.05, 0.05));
  }
  SECTION("grid with holes") {
    const int resolution = 6;
    const TriangleMesh full = unitSheet(resolution);
    // An N x N grid has 2N(N-1) + (N-1)^2 edges, 4(N-1) of them on the boundary.
    const std::size_t n = resolution;
    CHECK(makeSheet(full, material, HessianMode::Exact).asset->bends().size() ==
          2 * n * (n - 1) + (n - 1) * (n - 1) - 4 * (n - 1));
    const std::set<std::size_t> removed{7, 12, 13, 30, 49};
    TriangleMesh mesh;
    mesh.positions = full.positions;
    for (std::size_t t = 0; t < full.triangles.size(); ++t) {
      if (removed.count(t) != 0)
        continue;
      mesh.triangles.push_back(full.triangles[t]);
      mesh.restCoordinates.push_back(full.restCoordinates[t]);
    }
    const Sheet sheet = makeSheet(mesh, material, HessianMode::Exact);
    const double cellArea = 1.0 / ((resolution - 1) * (resolution - 1));
    double totalMass = 0.0;
    for (double mass : sheet.masses)
      totalMass += mass;
    const double area = 1.0 - 0.5 * cellArea * static_cast<double>(removed.size());
    CHECK(totalMass == Approx(material.density * area).epsilon(1e-12));
    CHECK(sheet.asset->totalRestArea() == Approx(area).epsilon(1e-12));
    CHECK(sheet.asset->bends().size() == interiorEdgeCount(mesh));
    CHECK(sheet.asset->bends().size() < interiorEdgeCount(full));
    checkForceIsMinusEnergyGradient(
        sheet, restPositions(sheet) + uniformVector(generator, sheet.size(), -0.05, 0.05));
  }
}

TEST_CASE("membrane energy of a uniform strain does not depend on the resolution",
          "[assembly][resolution]") {
  // (u, v) -> (1.01 u + 0.02 v, v, 0): 1% stretch along u and a slight shear, the same F in
  // every triangle, so the area-consistent energy is exactly area x energy density.
  const ClothMaterial material;
  const Vector3 wu(1.01, 0.0, 0.0), wv(0.02, 1.0, 0.0);
  const double expected = 0.5 * material.stretchStiffness *
                              (std::pow(wu.norm() - 1.0, 2) + std::pow(wv.norm() - 1.0, 2)) +
                          0.5 * material.shearStiffness * std::pow(wu.dot(wv), 2);
  std::vector<double> energies;
  for (int resolution : {8, 32}) {
    const Sheet sheet = makeSheet(unitSheet(resolution), material, HessianMode::Exact);
    Vector positions = restPositions(sheet);
    for (Index i = 0; i < sheet.asset->particleCount(); ++i) {
      const double u = positions(3 * i), v = positions(3 * i + 1);
      particle(positions, i) = u * wu + v * wv;
    }
    energies.push_back(internalEnergy(*sheet.asset, sheet.model, positions));
    CAPTURE(resolution, energies.back(), expected);
    CHECK(energies.back() == Approx(expected).epsilon(1e-9));
  }
  const double relativeGap = std::abs(energies[0] - energies[1]) / energies[1];
  INFO("relative gap " << std::scientific << relativeGap);
  CHECK(relativeGap < 1e-9);
}

TEST_CASE("bending energy of a cylinder converges with the resolution", "[assembly][resolution]") {
  // The unit sheet wrapped around an axis along v, radius R = 0.5 m: curvature 1/R across u.
  // The continuous reference is (k/2) integral kappa^2 dA = (k/2) 4 (1 m^2).
  ClothMaterial material = undampedMaterial();
  material.stretchStiffness = material.shearStiffness = 0.0;  // chords stretch slightly
  const double radius = 0.5;
  const double continuous = 0.5 * material.bendStiffness / (radius * radius) * 1.0;
  std::vector<double> energies;
  for (int resolution : {16, 32, 64}) {
    const Sheet sheet = makeSheet(unitSheet(resolution), material, HessianMode::Exact);
    Vector positions = restPositions(sheet);
    for (Index i = 0; i < sheet.asset->particleCount(); ++i) {
      const double u = positions(3 * i), v = positions(3 * i + 1);
      particle(positions, i) =
          Vector3(radius * std::sin(u / radius), v, radius * (1.0 - std::cos(u / radius)));
    }
    energies.push_back(internalEnergy(*sheet.asset, sheet.model, positions));
    const double ratio = energies.back() / continuous;
    CAPTURE(resolution, energies.back(), continuous, ratio);
    // On this grid only the edges along v bend (angle h/R), each with scale |e|^2/(A + A) = 1,
    // so the ratio is (N - 2)/(N - 1): the interior density is exactly (k/2) kappa^2 (k is the
    // bending modulus) and one column of edges is missing at the border.
    CHECK(ratio == Approx(double(resolution - 2) / (resolution - 1)).epsilon(1e-3));
  }
  // Successive resolutions within 5%, the two finest within 3%. (16 against 64 differs by
  // 5.2%, all of it the missing border column: 14/15 against 62/63.)
  CHECK(energies[0] == Approx(energies[1]).epsilon(0.05));
  CHECK(energies[1] == Approx(energies[2]).epsilon(0.03));
}

TEST_CASE("bending energy of a cylinder at an angle to the grid is resolution independent",
          "[assembly][resolution]") {
  // The unit sheet wrapped around an axis at `angle` to u in the (u, v) plane, radius 0.5 m:
  // each particle is placed by its coordinate s across the axis (bent onto the circle) and t
  // along it (kept), an isometry, so only bending has energy.
  ClothMaterial material = undampedMaterial();
  material.stretchStiffness = material.shearStiffness = 0.0;  // chords stretch slightly
  const double radius = 0.5;
  const double continuous = 0.5 * material.bendStiffness / (radius * radius) * 1.0;
  for (const double degrees : {30.0, 45.0}) {
    const double angle = degrees * std::numbers::pi / 180.0;
    const Vector2 along(std::cos(angle), std::sin(angle));
    const Vector2 across(-std::sin(angle), std::cos(angle));
    const Vector3 along3(along.x(), along.y(), 0.0), across3(across.x(), across.y(), 0.0);
    std::vector<double> ratios;
    for (int resolution : {32, 64}) {
      const Sheet sheet = makeSheet(unitSheet(resolution), material, HessianMode::Exact);
      Vector positions = restPositions(sheet);
      for (Index i = 0; i < sheet.asset->particleCount(); ++i) {
        const Vector2 uv(positions(3 * i) - 0.5, positions(3 * i + 1) - 0.5);
        const double s = uv.dot(across), t = uv.dot(along);
        particle(positions, i) = t * along3 + radius * std::sin(s / radius) * across3 +
                                 Vector3(0.0, 0.0, radius * (1.0 - std::cos(s / radius)));
      }
      ratios.push_back(internalEnergy(*sheet.asset, sheet.model, positions) / continuous);
      const double ratio = ratios.back();
      CAPTURE(degrees, resolution, ratio);
      // Not a target: a measured property of the edge-based energy on this triangulation, which
      // is anisotropic (about 0.98 along a grid axis, 1.37 at 30 degrees, 1.49 at 45 degrees at
      // 64 x 64). Asserted so that a change of the bending model that alters it shows up here.
      if (degrees == 45.0) {
        CHECK(ratio > 1.2);
        CHECK(ratio < 1.8);
      }
    }
    // What we want in every direction: the energy does not depend on the resolution.
    CAPTURE(degrees, ratios[0], ratios[1]);
    CHECK(ratios[0] == Approx(ratios[1]).epsilon(0.05));
  }
}
