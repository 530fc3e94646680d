#pragma once
// What `largesteps bench` measures beyond the run statistics: the accuracy of a step's solve
// against an exact one, the triad bandwidth of the machine, and the fitted exponent of cost.

#include <cstddef>
#include <vector>

#include "largesteps/cloth/cloth.h"
#include "largesteps/cloth/filtered_pcg.h"
#include "largesteps/cloth/implicit_euler.h"
#include "largesteps/cloth/prefiltered_pcg.h"

namespace largesteps::tools {

// One captured system, solved exactly and again by the run's solver from a cold start.
struct SolveCheck {
  double error = 0.0;  // |dv - dv_exact| / |dv_exact|, 2-norms; NaN when the exact solve failed
  int iterations = 0;  // of the re-solve
  double ms = 0.0;     // wall clock of the re-solve (the exact solve is not timed)
  bool converged = false;
  // With `compareEigen`: Eigen's ConjugateGradient (diagonal preconditioner) on the same
  // prefiltered system, from dv = z to the filtered residual the re-solve reached.
  double residual = 0.0, eigenMs = 0.0;
  int eigenIterations = 0;
};

// Re-solves the systems of a run's steps with the run's own solver, settings and thread count.
// Keeps its solver between checks, as the run keeps its own: the multigrid levels are built
// once per pattern, outside the timer.
class SolveChecker {
 public:
  SolveChecker(const cloth::PcgSettings& settings, int threads, bool compareEigen);
  // The last system `implicit` solved, with the masses of `cloth`.
  SolveCheck check(const cloth::ImplicitEuler& implicit, const cloth::Cloth& cloth);
  // Bytes of matrix data one iteration streams (multigrid only; 0 before a check).
  double bytesPerIteration() const;

 private:
  cloth::PcgSettings settings_;
  int threads_;
  bool compareEigen_;
  cloth::PrefilteredPcg multigrid_;
  cloth::FilteredPcg paper_;
  cloth::Vector velocityChange_;
  bool warmedUp_ = false;
};

// Best of `repetitions` single-thread passes of a[i] = b[i] + s c[i] over three arrays of
// `workingSetBytes` together, in GB/s counting 24 bytes an element.
double triadBandwidth(std::size_t workingSetBytes, int repetitions);

// Least-squares slope of log(ms) against log(particles); NaN with fewer than two sizes.
// Points with ms <= 0 (failed, untimed) are left out.
double fittedExponent(const std::vector<double>& particles, const std::vector<double>& ms);

}  // namespace largesteps::tools
