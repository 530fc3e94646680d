// largesteps bench: times hanging-sheet at several resolutions (single thread), compares the
// filtered PCG with Eigen's ConjugateGradient on systems captured from the same runs, fits the
// exponent of cost against particle count, and writes the figures as JSON.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "largesteps/cloth/implicit_euler.h"
#include "largesteps/cloth/reference_solver.h"
#include "largesteps/engine/run_statistics.h"
#include "scene_options.h"

namespace largesteps::tools {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// One captured system solved by both paths from the same cold start (dv = z), the PCG at the
// run's tolerance, Eigen's CG to the same filtered residual the PCG reached.
struct SolverComparison {
  double pcgMs = 0.0, eigenMs = 0.0;
  int pcgIterations = 0, eigenIterations = 0;
  double pcgResidual = 0.0, eigenResidual = 0.0;
};

SolverComparison compareSolvers(const cloth::ImplicitEuler& implicit,
                                const cloth::PcgSettings& settings) {
  const cloth::BlockSparseMatrix& matrix = implicit.lastMatrix();
  const cloth::Vector& b = implicit.lastRightHandSide();
  const cloth::ParticleFilter& filter = implicit.lastFilter();
  const cloth::Vector& z = implicit.lastTargetVelocityChange();
  SolverComparison comparison;

  cloth::FilteredPcg pcg;
  cloth::Vector velocityChange = cloth::Vector::Zero(b.size());
  auto start = Clock::now();
  const cloth::PcgResult result = pcg.solve(matrix, b, filter, z, settings, velocityChange);
  comparison.pcgMs = millisecondsSince(start);
  comparison.pcgIterations = result.iterations;
  comparison.pcgResidual = cloth::filteredRelativeResidual(matrix, b, filter, z, velocityChange);

  // Eigen's side: the prefiltered system is built outside the timer (our PCG applies the filter
  // as it goes, so building S A S is a cost of this comparison, not of a CG).
  const cloth::PrefilteredSystem system = cloth::prefilteredSystem(matrix, b, filter, z);
  bool succeeded = false;
  start = Clock::now();
  const cloth::Vector eigen = cloth::solveEigenConjugateGradient(
      system, z, comparison.pcgResidual, settings.maxIterations, comparison.eigenIterations,
      succeeded);
  comparison.eigenMs = millisecondsSince(start);
  comparison.eigenResidual = cloth::filteredRelativeResidual(matrix, b, filter, z, eigen);
  return comparison;
}

struct BenchRun {
  int resolution = 0;
  int particles = 0;
  engine::RunStatistics statistics;
  std::vector<SolverComparison> comparisons;
  bool failed = false;
};

BenchRun benchOne(samples::SceneOptions options, int resolution, int frames) {
  options.resolution = resolution;
  options.frames = frames;
  engine::Scene scene = samples::buildHangingSheet(options);
  engine::ClothComponent& component = *scene.loop->components().front();
  auto* implicit = dynamic_cast<cloth::ImplicitEuler*>(&component.cloth().integrator());
  BenchRun run;
  run.resolution = resolution;
  run.particles = component.cloth().asset().particleCount();
  engine::RunRecorder recorder;
  const int compareEvery = std::max(1, scene.frames / 3);
  for (int frame = 1; frame <= scene.frames; ++frame) {
    const engine::FrameRecord record = scene.loop->tick();
    recorder.record(record.components.front().profile, false);
    if (implicit != nullptr && frame % compareEvery == 0) {
      run.comparisons.push_back(compareSolvers(*implicit, options.cloth.solver));
    }
  }
  run.statistics = recorder.statistics();
  const cloth::ClothState& state = component.cloth().state();
  run.failed = run.statistics.failedFrames > 0 || !state.positions.allFinite();
  return run;
}

// Least-squares slope of log(ms per frame) against log(particles).
double fittedExponent(const std::vector<BenchRun>& runs) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const BenchRun& run : runs) {
    if (run.failed || run.statistics.msMedian <= 0.0) continue;
    const double x = std::log(double(run.particles)), y = std::log(run.statistics.msMedian);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  const double spread = n * sxx - sx * sx;
  // Fewer than two different sizes: no exponent can be fitted.
  if (n < 2 || !(spread > 1e-12)) return std::numeric_limits<double>::quiet_NaN();
  return (n * sxy - sx * sy) / spread;
}

}  // namespace

int benchCommand(const std::vector<std::string>& list) {
  ArgumentList arguments("bench", list);
  samples::SceneOptions options;
  std::string jsonPath = "output/bench.json";
  std::vector<int> resolutions;
  int frames = 60;
  while (!arguments.done()) {
    const std::string flag = arguments.take();
    if (flag == "--json") {
      jsonPath = arguments.value(flag);
    } else if (flag == "--res") {
      resolutions.push_back(arguments.wholeNumber(flag, 3, 256));
    } else if (flag == "--frames") {
      frames = arguments.wholeNumber(flag, 1, 100000);
    } else if (flag != "--res" && parseSceneFlag(flag, arguments, options)) {
      continue;
    } else {
      arguments.fail("unknown argument '" + flag + "'");
    }
  }
  if (resolutions.empty()) resolutions = {16, 32, 64, 128};
  {
    // Find out now, not after minutes of benchmarking, that the JSON cannot be written.
    const std::filesystem::path parent = std::filesystem::path(jsonPath).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    std::ofstream probe(jsonPath, std::ios::app);
    if (!probe) throw std::runtime_error("cannot write " + jsonPath);
  }

  std::printf("largesteps bench: hanging-sheet, %d frames at %.0f fps, 1 thread, PCG tolerance %g\n",
              frames, options.framesPerSecond > 0 ? options.framesPerSecond : 30.0,
              options.cloth.solver.tolerance);
  std::printf("%5s %9s %9s %9s %8s %8s %8s %8s %9s %9s %8s %7s\n", "res", "particles",
              "ms/frame", "p95", "steps/f", "cg/step", "forces", "assembly", "solve",
              "eigen/pcg", "strain", "status");
  std::vector<BenchRun> runs;
  for (int resolution : resolutions) {
    runs.push_back(benchOne(options, resolution, frames));
    const BenchRun& run = runs.back();
    const auto& s = run.statistics;
    double pcgMs = 0, eigenMs = 0;
    for (const auto& c : run.comparisons) pcgMs += c.pcgMs, eigenMs += c.eigenMs;
    std::printf("%5d %9d %9.3f %9.3f %8.2f %8.1f %8.3f %8.3f %9.3f %9.2f %8.4f %7s\n",
                run.resolution, run.particles, s.msMedian, s.msP95, s.stepsPerFrame(),
                s.cgIterationsPerStep(), s.msForcesMedian, s.msAssemblyMedian, s.msSolveMedian,
                pcgMs > 0 ? eigenMs / pcgMs : 0.0, s.finalStrain, run.failed ? "FAILED" : "ok");
    std::fflush(stdout);
  }
  const double exponent = fittedExponent(runs);
  if (std::isnan(exponent)) {
    std::printf("fitted exponent of ms per frame against particles: n/a (needs two sizes)\n");
  } else {
    std::printf("fitted exponent of ms per frame against particles: %.3f\n", exponent);
  }
  std::printf("(forces, assembly, solve: median ms per frame of each stage; eigen/pcg: time of "
              "Eigen's CG over ours on systems captured every %d frames, both from dv = z to the same "
              "final residual; strain: largest | |w| - 1 | after the last frame)\n",
              std::max(1, frames / 3));

  {
    nlohmann::json json;
    json["scene"] = "hanging-sheet";
    json["threads"] = 1;
    if (std::isnan(exponent)) {
      json["fitted_exponent"] = nullptr;
    } else {
      json["fitted_exponent"] = exponent;
    }
    for (const BenchRun& run : runs) {
      const auto& s = run.statistics;
      nlohmann::json entry = {
          {"scene", "hanging-sheet"},         {"res", run.resolution},
          {"particles", run.particles},       {"frames", s.frames},
          {"ms_per_frame_median", s.msMedian}, {"ms_per_frame_p95", s.msP95},
          {"ms_per_frame_wall_median", s.msWallMedian},
          {"steps_per_frame", s.stepsPerFrame()}, {"rejected", s.rejected},
          {"cg_iterations_mean", s.cgIterationsPerStep()},
          {"ms_forces_median", s.msForcesMedian}, {"ms_assembly_median", s.msAssemblyMedian},
          {"ms_solve_median", s.msSolveMedian},   {"final_strain", s.finalStrain},
          {"peak_strain", s.peakStrain},         {"failed", run.failed}};
      for (const SolverComparison& c : run.comparisons) {
        entry["solver_comparison"].push_back(
            {{"pcg_ms", c.pcgMs}, {"pcg_iterations", c.pcgIterations},
             {"pcg_residual", c.pcgResidual}, {"eigen_cg_ms", c.eigenMs},
             {"eigen_cg_iterations", c.eigenIterations}, {"eigen_cg_residual", c.eigenResidual}});
      }
      json["runs"].push_back(entry);
    }
    std::ofstream file(jsonPath);
    if (!file) throw std::runtime_error("cannot write " + jsonPath);
    file << json.dump(2) << "\n";
    file.close();
    if (!file) throw std::runtime_error("cannot write " + jsonPath);
    std::printf("wrote %s\n", jsonPath.c_str());
  }
  bool anyFailed = false;
  for (const BenchRun& run : runs) anyFailed = anyFailed || run.failed;
  return anyFailed ? 1 : 0;
}

}  // namespace largesteps::tools
