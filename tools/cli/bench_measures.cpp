#include "bench_measures.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "largesteps/cloth/reference_solver.h"

namespace largesteps::tools {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

SolveChecker::SolveChecker(const cloth::PcgSettings& settings, int threads, bool compareEigen)
    : settings_(settings), threads_(threads), compareEigen_(compareEigen) {
  settings_.warmStart = false;  // every re-solve starts cold, from dv = z
}

SolveCheck SolveChecker::check(const cloth::ImplicitEuler& implicit, const cloth::Cloth& cloth) {
  const cloth::BlockSparseMatrix& matrix = implicit.lastMatrix();
  const cloth::Vector& b = implicit.lastRightHandSide();
  const cloth::ParticleFilter& filter = implicit.lastFilter();
  const cloth::Vector& z = implicit.lastTargetVelocityChange();
  const bool multigrid = settings_.preconditioner == cloth::Preconditioner::Multigrid;
  auto solve = [&] {
    velocityChange_ = cloth::Vector::Zero(b.size());
    return multigrid ? multigrid_.solve(matrix, b, filter, z, settings_, threads_,
                                        velocityChange_, &cloth.masses())
                     : paper_.solve(matrix, b, filter, z, settings_, velocityChange_,
                                    &cloth.masses());
  };
  // The first solve for a pattern builds the multigrid levels (and sizes every buffer): a
  // one-off cost the run pays once, kept out of the per-solve time.
  if (!warmedUp_) {
    solve();
    warmedUp_ = true;
  }
  SolveCheck check;
  const auto start = Clock::now();
  const cloth::PcgResult result = solve();
  check.ms = millisecondsSince(start);
  check.iterations = result.iterations;
  check.converged = result.converged;

  const cloth::ReferenceSolveResult exact = cloth::solveDirect(matrix, b, filter, z);
  const double size = exact.succeeded ? exact.velocityChange.norm() : 0.0;
  check.error = size > 0.0 ? (velocityChange_ - exact.velocityChange).norm() / size
                           : std::numeric_limits<double>::quiet_NaN();
  if (compareEigen_) {
    check.residual = cloth::filteredRelativeResidual(matrix, b, filter, z, velocityChange_);
    // The prefiltered system is built outside the timer: ours applies the filter as it goes.
    const cloth::PrefilteredSystem system = cloth::prefilteredSystem(matrix, b, filter, z);
    bool succeeded = false;
    const auto eigenStart = Clock::now();
    cloth::solveEigenConjugateGradient(system, z, check.residual, settings_.maxIterations,
                                       check.eigenIterations, succeeded);
    check.eigenMs = millisecondsSince(eigenStart);
  }
  return check;
}

double SolveChecker::bytesPerIteration() const { return multigrid_.bytesPerIteration(); }

double triadBandwidth(std::size_t workingSetBytes, int repetitions) {
  const std::size_t n = std::max<std::size_t>(4096, workingSetBytes / 24);
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  const double s = 0.5;
  double best = std::numeric_limits<double>::infinity();
  volatile double sink = 0.0;
  for (int repetition = 0; repetition < repetitions; ++repetition) {
    double* __restrict out = a.data();
    const double* __restrict left = b.data();
    const double* __restrict right = c.data();
    const auto start = Clock::now();
    for (std::size_t i = 0; i < n; ++i) out[i] = left[i] + s * right[i];
    best = std::min(best, millisecondsSince(start));
    sink = sink + a[static_cast<std::size_t>(repetition) * 7919 % n];
  }
  return 24.0 * static_cast<double>(n) / (best * 1e-3) / 1e9;
}

double fittedExponent(const std::vector<double>& particles, const std::vector<double>& ms) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < particles.size() && i < ms.size(); ++i) {
    if (!(ms[i] > 0.0)) continue;
    const double x = std::log(particles[i]), y = std::log(ms[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  const double spread = n * sxx - sx * sx;
  if (n < 2 || !(spread > 1e-12)) return std::numeric_limits<double>::quiet_NaN();
  return (n * sxy - sx * sy) / spread;
}

}  // namespace largesteps::tools
