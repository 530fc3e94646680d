#include "kernel_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

#include "largesteps/cloth/cloth_asset.h"
#include "largesteps/cloth/force_model.h"
#include "largesteps/cloth/material.h"

namespace largesteps::tools {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kRepetitions = 40;

// One step's inputs on a 1 m sheet: stretched along u, compressed along v, sheared, and bent
// into a wave of 5 cm, moving with a smooth velocity field, so that every branch of the
// kernels (compression, shear of both signs, folds of both signs) is taken.
struct KernelCase {
  std::shared_ptr<const cloth::ClothAsset> asset;
  cloth::ForceModel model;
  std::vector<double> masses;  // kg
  cloth::Vector positions, velocities, correction, externalForce;
  cloth::SystemCoefficients coefficients;
};

KernelCase makeCase(int resolution) {
  const cloth::TriangleMesh mesh =
      cloth::makeGridSheet(resolution, 1.0, 1.0, cloth::Vector3::Zero(), cloth::Vector3::UnitY());
  KernelCase kernel;
  kernel.asset = cloth::ClothAsset::fromMesh(mesh);
  const cloth::ClothMaterial material;
  kernel.model = cloth::ForceModel::fromMaterial(material);
  for (double area : kernel.asset->lumpedAreas())
    kernel.masses.push_back(material.density * area);
  const cloth::Index n = kernel.asset->particleCount();
  kernel.positions.resize(3 * n);
  kernel.velocities.resize(3 * n);
  const double pi = std::numbers::pi;
  for (cloth::Index i = 0; i < n; ++i) {
    const double u = mesh.positions[i].x(), v = mesh.positions[i].y();
    cloth::particle(kernel.positions, i) = cloth::Vector3(
        u * (1.0 + 0.01 * std::sin(3.0 * pi * v)), 0.98 * v + 0.05 * u * std::cos(pi * v),
        0.05 * std::sin(2.0 * pi * u) * std::sin(3.0 * pi * v));
    cloth::particle(kernel.velocities, i) =
        cloth::Vector3(0.1 * std::sin(5.0 * u + 1.0), 0.1 * std::cos(4.0 * v - 2.0 * u),
                       0.3 * std::sin(3.0 * u * v + 0.5));
  }
  const double stepSize = 1.0 / 30.0;
  kernel.coefficients = cloth::SystemCoefficients::backwardEuler(stepSize);
  kernel.correction = stepSize * kernel.velocities;
  kernel.externalForce = cloth::Vector::Zero(3 * n);
  for (cloth::Index i = 0; i < n; ++i)
    kernel.externalForce[3 * i + 1] = -9.81 * kernel.masses[i];
  return kernel;
}

// The smallest mean ms per call over `repetitions` timed runs of `calls` calls each.
template <class Kernel>
double bestMsPerCall(int repetitions, int calls, Kernel&& kernel) {
  double best = INFINITY;
  for (int repetition = 0; repetition < repetitions; ++repetition) {
    const Clock::time_point start = Clock::now();
    for (int call = 0; call < calls; ++call)
      kernel();
    const std::chrono::duration<double, std::milli> elapsed = Clock::now() - start;
    best = std::min(best, elapsed.count() / calls);
  }
  return best;
}

}  // namespace

void runKernelBench() {
  std::printf(
      "largesteps bench --kernels: ms per call on one thread, best of %d repetitions; "
      "a deformed, moving grid sheet, backward Euler at h = 1/30 s\n",
      kRepetitions);
  std::printf("%5s %9s %9s %7s %10s %10s %10s %22s %22s\n", "res", "particles", "triangles",
              "bends", "evaluate", "assemble", "together", "|b| (N s)", "|A|_F (kg)");
  for (const int resolution : {16, 24, 32, 64}) {
    const KernelCase kernel = makeCase(resolution);
    cloth::ElementBuffers buffers;
    buffers.resize(*kernel.asset);
    cloth::BlockSparseMatrix matrix(kernel.asset->pattern());
    cloth::Vector rightHandSide(3 * kernel.asset->particleCount());
    auto evaluate = [&] {
      cloth::evaluateElements(*kernel.asset, kernel.model, kernel.positions, kernel.velocities,
                              kernel.correction, kernel.coefficients, buffers, 1);
    };
    auto assemble = [&] {
      cloth::assembleSystem(*kernel.asset, buffers, kernel.coefficients, kernel.masses,
                            kernel.externalForce, &matrix, rightHandSide, 1);
    };
    evaluate();
    assemble();
    // Short repetitions (about 1 ms of work each) and many of them: on a machine shared with
    // other work the best one is the one no other process interrupted.
    const int calls = std::max(1, 3000 / kernel.asset->particleCount());
    const double msEvaluate = bestMsPerCall(kRepetitions, calls, evaluate);
    const double msAssemble = bestMsPerCall(kRepetitions, calls, assemble);
    const double matrixNorm =
        Eigen::Map<const cloth::Vector>(matrix.values(), 9 * matrix.pattern().slotCount()).norm();
    std::printf("%5d %9d %9zu %7zu %10.4f %10.4f %10.4f %22.15e %22.15e\n", resolution,
                kernel.asset->particleCount(), kernel.asset->triangles().size(),
                kernel.asset->bends().size(), msEvaluate, msAssemble, msEvaluate + msAssemble,
                rightHandSide.norm(), matrixNorm);
  }
}

}  // namespace largesteps::tools
