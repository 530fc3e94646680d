// largesteps tolerance: the measurement behind the default solver tolerance. Runs hanging-sheet
// at several resolutions and, on systems captured from the run, solves each with the multigrid
// solver at a range of tolerances (and the paper's solver at its classic ones), printing the
// worst error of dv against an exact solve beside the iterations and time it cost.

#include <algorithm>
#include <cstdio>

#include "bench_measures.h"
#include "commands.h"
#include "scene_options.h"

namespace largesteps::tools {
namespace {

struct Candidate {
  std::string label;
  cloth::PcgSettings settings;
};

struct Tally {
  double worstError = 0.0, milliseconds = 0.0;
  int iterations = 0, solves = 0;
  bool allConverged = true;
};

}  // namespace

int toleranceCommand(const std::vector<std::string>& list) {
  ArgumentList arguments("tolerance", list);
  std::vector<int> resolutions;
  int frames = 60;
  while (!arguments.done()) {
    const std::string flag = arguments.take();
    if (flag == "--res") {
      resolutions.push_back(arguments.wholeNumber(flag, 3, 256));
    } else if (flag == "--frames") {
      frames = arguments.wholeNumber(flag, 4, 100000);
    } else {
      arguments.fail("unknown argument '" + flag + "'");
    }
  }
  if (resolutions.empty())
    resolutions = {32, 64, 128};

  std::vector<Candidate> candidates;
  for (double tolerance : {0.1, 0.05, 0.03, 0.01, 0.001}) {
    cloth::PcgSettings settings;
    settings.tolerance = tolerance;
    char label[64];
    std::snprintf(label, sizeof label, "multigrid, error rule %g", tolerance);
    candidates.push_back({label, settings});
  }
  for (double tolerance : {1e-2, 1e-3}) {
    cloth::PcgSettings settings = cloth::PcgSettings::paper();
    settings.tolerance = tolerance;
    char label[64];
    std::snprintf(label, sizeof label, "paper, residual rule %g", tolerance);
    candidates.push_back({label, settings});
  }

  std::printf(
      "largesteps tolerance: hanging-sheet, %d frames at 30 fps; systems captured at 4 "
      "frames of the run, each solved from dv = z on 1 thread\n",
      frames);
  std::printf("%5s  %-32s %9s %9s %9s\n", "res", "solver", "worst err", "cg/solve", "ms/solve");
  const int captureFrames[4] = {std::max(1, frames / 12), frames / 4, (2 * frames) / 3, frames};
  for (int resolution : resolutions) {
    samples::SceneOptions options;
    options.resolution = resolution;
    options.frames = frames;
    options.cloth.threads = 1;
    engine::Scene scene = samples::buildHangingSheet(options);
    const cloth::Cloth& sheet = scene.loop->components().front()->cloth();
    const auto& implicit = dynamic_cast<const cloth::ImplicitEuler&>(sheet.integrator());
    std::vector<SolveChecker> checkers;
    for (const Candidate& candidate : candidates)
      checkers.emplace_back(candidate.settings, 1, false);
    std::vector<Tally> tallies(candidates.size());
    for (int frame = 1; frame <= frames; ++frame) {
      scene.loop->tick();
      if (std::find(std::begin(captureFrames), std::end(captureFrames), frame) ==
          std::end(captureFrames)) {
        continue;
      }
      for (std::size_t k = 0; k < candidates.size(); ++k) {
        const SolveCheck check = checkers[k].check(implicit, sheet);
        Tally& tally = tallies[k];
        tally.worstError = std::max(tally.worstError, check.error);
        tally.milliseconds += check.ms;
        tally.iterations += check.iterations;
        tally.allConverged = tally.allConverged && check.converged;
        ++tally.solves;
      }
    }
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const Tally& tally = tallies[k];
      std::printf("%5d  %-32s %8.2f%% %9.1f %9.3f%s\n", resolution, candidates[k].label.c_str(),
                  100.0 * tally.worstError, double(tally.iterations) / tally.solves,
                  tally.milliseconds / tally.solves, tally.allConverged ? "" : "  (not converged)");
    }
    std::fflush(stdout);
  }
  std::printf(
      "(worst err: largest |dv - dv_exact| / |dv_exact| over the captured systems, against "
      "a sparse Cholesky solve; ms/solve: wall clock of one solve, the multigrid update "
      "included, the exact solve not)\n");
  return 0;
}

}  // namespace largesteps::tools
