// The frame budget (cloth/frame_budget.h) under a deterministic clock: the cost model it learns,
// a budget several times below a scene's unbudgeted cost kept on every frame the rules allow,
// what each frame reports it gave up, and runs that repeat bit for bit on one thread and on two.
// No test here reads a real clock: the milliseconds belong to the benchmark (largesteps budget).

#include <catch2/catch.hpp>

#include <cstring>

#include "scene_test_support.h"

using namespace largesteps;

namespace {

// Charges 0.5 ms an attempt and 0.1 ms a CG iteration: about the cost of a 32x32 sheet here.
constexpr double kMsPerAttempt = 0.5, kMsPerIteration = 0.1;

struct BudgetedRun {
  std::vector<cloth::FrameProfile> frames;
  std::vector<double> unbudgetedCost;  // ms per frame by the work clock, for a run without budget
  cloth::Vector positions;
};

// Runs the hanging sheet (released flat, so its first frames are violent) for `frames` frames
// with `budgetMs` under the work clock; 0 runs it without a budget.
BudgetedRun runSheet(double budgetMs, int frames, int resolution = 32, int threads = 1,
                     double stiffnessScale = 1.0) {
  samples::SceneOptions options;
  options.resolution = resolution;
  options.cloth.threads = threads;
  options.stiffnessScale = stiffnessScale;
  options.cloth.budget.budgetMs = budgetMs;
  engine::Scene scene = samples::buildHangingSheet(options);
  cloth::Cloth& sheet = testing::firstCloth(scene);
  cloth::WorkClock clock(kMsPerAttempt, kMsPerIteration);
  sheet.setBudgetClock(&clock);
  BudgetedRun run;
  for (int frame = 0; frame < frames; ++frame) {
    const cloth::WorkDone before = sheet.budget().work();
    run.frames.push_back(scene.loop->tick().components.front().profile);
    const cloth::WorkDone after = sheet.budget().work();
    run.unbudgetedCost.push_back(kMsPerAttempt * double(after.attempts - before.attempts) +
                                 kMsPerIteration * double(after.cgIterations - before.cgIterations));
  }
  run.positions = sheet.state().positions;
  return run;
}

}  // namespace

TEST_CASE("the cost model learns an attempt's fixed and per-iteration cost", "[budget]") {
  cloth::StepCostModel model;
  CHECK_FALSE(model.trained());
  const int iterations[] = {12, 7, 15, 9, 20, 11, 8};
  for (int k : iterations) model.learn(k, 0.4 + 0.05 * k);
  CHECK(model.fixedMs() == Approx(0.4).epsilon(1e-9));
  CHECK(model.iterationMs() == Approx(0.05).epsilon(1e-9));
  CHECK(model.predict(10) == Approx(0.9).epsilon(1e-9));
  // Exact costs (a work clock's) leave no residual, so the plan holds nothing back.
  CHECK(model.residualMs() == 0.0);

  // Costs scattered by +-0.03 ms about the same line: the fit stays near it and its residual
  // reads the scatter.
  cloth::StepCostModel noisy;
  for (int n = 0; n < 70; ++n) {
    const int k = iterations[n % 7];
    noisy.learn(k, 0.4 + 0.05 * k + (n % 2 == 0 ? 0.03 : -0.03));
  }
  CHECK(noisy.predict(10) == Approx(0.9).epsilon(0.03));
  CHECK(noisy.residualMs() > 0.02);
  CHECK(noisy.residualMs() < 0.035);

  // With no spread in the counts there is no slope: a third of the cost is taken as fixed.
  cloth::StepCostModel flat;
  for (int k = 0; k < 5; ++k) flat.learn(10, 3.0);
  CHECK(flat.fixedMs() == Approx(1.0));
  CHECK(flat.iterationMs() == Approx(0.2));

  // Old attempts are forgotten: after a cloth's cost doubled, the prediction follows.
  for (int k = 0; k < 60; ++k) model.learn(iterations[k % 7], 2.0 * (0.4 + 0.05 * iterations[k % 7]));
  CHECK(model.predict(10) == Approx(1.8).epsilon(1e-3));
}

TEST_CASE("a budget several times below the unbudgeted cost is kept on every frame but those it "
          "may not trade, and the frames say what they gave up",
          "[budget]") {
  // A sheet 100 times stiffer than the default: its solves take 30 to 70 iterations, so a frame
  // costs 3.5 to 7.7 ms by the work clock, against a budget of 1.5 ms.
  const int frames = 45;
  const double stiffness = 100.0, budget = 1.5;
  const BudgetedRun free = runSheet(0.0, frames, 32, 1, stiffness);
  std::vector<double> sorted = free.unbudgetedCost;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  CAPTURE(median, sorted.back(), budget);
  CHECK(sorted[frames / 4] > 2.0 * budget);
  CHECK(median > 3.0 * budget);
  for (const cloth::FrameProfile& frame : free.frames) CHECK(frame.iterationCap == 0);

  const BudgetedRun kept = runSheet(budget, frames, 32, 1, stiffness);
  int over = 0, overWithoutReason = 0, looser = 0, refused = 0;
  for (std::size_t k = 1; k < kept.frames.size(); ++k) {
    const cloth::FrameProfile& frame = kept.frames[k];
    CAPTURE(k + 1, frame.budgetMsUsed, frame.steps, frame.rejected, frame.forcedRetries,
            frame.solveErrorMax, frame.subdivisionsRefused);
    CHECK_FALSE(frame.failed);
    CHECK(frame.budgetMs == budget);
    // Every solve after the first frame had its iterations capped, at no fewer than the minimum.
    CHECK(frame.iterationCap >= cloth::BudgetSettings{}.minimumIterations);
    CHECK(frame.overBudget == (frame.budgetMsUsed > budget * (1.0 + 1e-9)));
    if (frame.overBudget) {
      ++over;
      // Over only when something it never trades forced a retry.
      if (frame.forcedRetries == 0) ++overWithoutReason;
    }
    if (frame.solveErrorMax > 0.03 * 1.01) ++looser;
    if (frame.subdivisionsRefused > 0) ++refused;
    CHECK(frame.maxStrain <= 0.10 + 2e-3);
  }
  CAPTURE(over, looser, refused);
  CHECK(overWithoutReason == 0);
  CHECK(over <= 2);
  // What it traded: looser solves on most frames (these steady frames had nothing to subdivide).
  CHECK(looser > frames / 2);
}

TEST_CASE("where the stepper would halve, the budget keeps the strain-limited step", "[budget]") {
  // After five quiet frames the sheet is pulled to 115% of its length away from its pins: the
  // unbudgeted stepper halves that frame's step again and again, the budgeted one keeps one
  // step, limited to the strain bounds, and says so.
  const auto run = [](double budgetMs) {
    samples::SceneOptions options;
    options.cloth.budget.budgetMs = budgetMs;
    engine::Scene scene = samples::buildHangingSheet(options);
    cloth::Cloth& sheet = testing::firstCloth(scene);
    cloth::WorkClock clock(kMsPerAttempt, kMsPerIteration);
    sheet.setBudgetClock(&clock);
    testing::runFrames(scene, 5);
    cloth::Vector& x = sheet.state().positions;
    for (cloth::Index i = 0; i < sheet.asset().particleCount(); ++i) x[3 * i + 2] *= 1.15;
    return scene.loop->tick().components.front().profile;
  };
  const cloth::FrameProfile free = run(0.0), kept = run(1.5);
  CAPTURE(free.steps, free.rejected, kept.steps, kept.rejected, kept.budgetMsUsed,
          kept.subdivisionsRefused, kept.maxStrain);
  CHECK(free.rejected >= 2);
  CHECK(kept.subdivisionsRefused >= 1);
  CHECK(kept.steps < free.steps);
  CHECK_FALSE(kept.overBudget);
  CHECK_FALSE(kept.failed);
  CHECK(kept.maxStrain <= 0.10 + 2e-3);
}

TEST_CASE("a 1000 times stiffer sheet with a budget of one step's cost stays finite, its strain "
          "bounded",
          "[budget]") {
  // One attempt of ten iterations: the stiff sheet's solves want far more, and its first frames
  // many halvings.
  const double budget = kMsPerAttempt + 10.0 * kMsPerIteration;
  const BudgetedRun run = runSheet(budget, 60, 32, 1, 1000.0);
  double peak = 0.0;
  int refused = 0;
  for (const cloth::FrameProfile& frame : run.frames) {
    CHECK_FALSE(frame.failed);
    peak = std::max(peak, frame.maxStrain);
    refused += frame.subdivisionsRefused;
  }
  CAPTURE(peak, refused);
  CHECK(run.positions.allFinite());
  CHECK(peak <= 0.10 + 2e-3);
}

TEST_CASE("a budgeted run under the work clock is the same bit for bit, on one thread and on two",
          "[budget][determinism]") {
  // 128x128 is large enough to take two threads (one per 8192 particles).
  const BudgetedRun one = runSheet(20.0, 3, 128, 1);
  const BudgetedRun again = runSheet(20.0, 3, 128, 1);
  const BudgetedRun two = runSheet(20.0, 3, 128, 2);
  REQUIRE(one.positions.size() == two.positions.size());
  CHECK(std::memcmp(one.positions.data(), again.positions.data(),
                    sizeof(double) * one.positions.size()) == 0);
  CHECK(std::memcmp(one.positions.data(), two.positions.data(),
                    sizeof(double) * one.positions.size()) == 0);
  // And the budget did something: the frames traded accuracy for it.
  double loosest = 0.0;
  for (const cloth::FrameProfile& frame : one.frames) loosest = std::max(loosest, frame.solveErrorMax);
  CHECK(loosest > 0.03 * 1.01);
}
