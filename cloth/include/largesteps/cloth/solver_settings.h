#pragma once
// Settings and result of the linear solve of a step, shared by the paper's filtered PCG
// (filtered_pcg.h, the reference) and the multigrid-preconditioned prefiltered PCG
// (prefiltered_pcg.h, the default).

#include "largesteps/cloth/multigrid_preconditioner.h"

namespace largesteps::cloth {

enum class Preconditioner {
  BlockJacobi,  // the paper's: inverted 3x3 diagonal blocks, in its modified PCG
  Multigrid,    // aggregation multigrid W-cycle on the prefiltered system
};

enum class StoppingRule {
  // The classic rule: r^T P^-1 r < tolerance^2 r0^T P^-1 r0 (r0 the cold-start residual).
  Residual,
  // Bounds the error of the velocity change relative to its size in the mass norm
  // (|v|_m^2 = sum_i m_i |v_i|^2, kinetic energy): stop at iteration k once
  //   sum_{j=k-d+1..k} alpha_j r_j^T s_j  <  tolerance^2 |dv_k+1|_m^2.
  // The left side is the Hestenes-Stiefel estimate of |y* - y_{k-d+1}|_A^2, the error in the
  // energy norm of the system (Strakos and Tichy 2002; d = errorDelay), and on the free
  // subspace A = M + h D + h^2 K >= M, so the energy norm bounds the mass norm of the error.
  // The estimate is a lower bound that becomes tight when convergence is fast, and the iterate
  // returned is d steps further on, so its error is usually smaller still; measured against
  // exact solves the 2-norm error of dv came out between 0.4 and 1.1 times the estimate
  // (README, "Solver tolerance"), so it is an estimate, not a guarantee. The energy norm alone
  // is not the measure: stiff stretch modes dominate it, and a 1% energy error left 17% error
  // in dv on a 128x128 sheet, all of it in smooth, soft modes.
  EnergyError,
};

struct PcgSettings {
  Preconditioner preconditioner = Preconditioner::Multigrid;
  StoppingRule stoppingRule = StoppingRule::EnergyError;
  // Relative tolerance of the stopping rule. The default, 0.03 for the EnergyError rule, is set
  // by measurement (`largesteps tolerance`, README "Solver tolerance"): on hanging sheets of
  // 32x32, 64x64 and 128x128 it left dv at most 1.4%, 1.9% and 2.9% from an exact solve; 0.05
  // left up to 6.0% at 128x128, 0.1 up to 7.6%.
  double tolerance = 0.03;
  int errorDelay = 2;
  // A guard against a solve that will not converge, never a way to save time: reaching it is a
  // failed solve, and the step that asked for it is rejected and retried smaller.
  int maxIterations = 5000;
  // Start from the previous step's dv (filtered, plus z) instead of from z alone (the paper).
  // Off by default, by measurement: at the classic 1e-2 residual tolerance the warm start lets a
  // solve stop close to the previous step's dv, which behaves like an explicit extrapolation of
  // the stiff modes. The 1000x-stiff 32x32 sheet then blows up under adaptive steps (strain 128
  // by frame 16), while from z it holds at one step per frame (README, "Warm start").
  bool warmStart = false;
  MultigridSettings multigrid;
  // Set for one solve by the frame budget (frame_budget.h), not by a user: the solve stops after
  // this many iterations at the latest, as a converged solve whatever its error (a conjugate
  // gradient cut short from a cold start errs on the damped side; the step's own checks judge
  // the result). 0: no allowance, the tolerance alone decides.
  int budgetIterations = 0;

  // The paper's solver as the reference: block Jacobi, residual rule at 1e-2.
  static PcgSettings paper() {
    PcgSettings settings;
    settings.preconditioner = Preconditioner::BlockJacobi;
    settings.stoppingRule = StoppingRule::Residual;
    settings.tolerance = 1e-2;
    return settings;
  }
};

struct PcgResult {
  int iterations = 0;
  double relativeResidual = 0.0;  // sqrt(r^T P^-1 r / r0^T P^-1 r0) at the end
  double estimatedError = 0.0;    // the EnergyError rule's estimate at the end (relative)
  bool converged = false;
};

// The stopping rules, one implementation for both solvers. Feed it every iteration.
class StoppingTest {
 public:
  // `reference`: r0^T P^-1 r0 of the cold start.
  StoppingTest(const PcgSettings& settings, double reference);

  // After the step dv += alpha p (rho = r^T s before it), with |dv|_m^2 after it: true when
  // the EnergyError rule is met (or the budget's allowance is spent).
  bool afterStep(double alpha, double rho, double velocityChangeMassNormSquared);
  // With the new rho = r^T s: true when the Residual rule is met (or the budget's allowance is
  // spent).
  bool residualMet(double rho) const;
  double relativeResidual(double rho) const;
  double estimatedError() const { return estimatedError_; }

 private:
  bool pastAllowance() const { return budgetIterations_ > 0 && steps_ >= budgetIterations_; }

  StoppingRule rule_;
  double toleranceSquared_;
  int budgetIterations_;
  int delay_;
  double reference_;
  double window_[16] = {};
  int steps_ = 0;
  double estimatedError_ = 1.0;
};

}  // namespace largesteps::cloth
