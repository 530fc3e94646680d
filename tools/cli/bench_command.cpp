// largesteps bench: times hanging-sheet at several resolutions with the paper's block-Jacobi
// filtered PCG (1 thread) and the multigrid prefiltered PCG (1 thread and N threads), checks the
// dv of captured steps against exact solves, relates the cost of a CG iteration to the
// machine's triad bandwidth, fits the exponent of cost against particle count, and writes the
// figures as JSON.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "bench_measures.h"
#include "commands.h"
#include "contact_bench.h"
#include "coupling_bench.h"
#include "kernel_bench.h"
#include "largesteps/cloth/parallel.h"
#include "largesteps/engine/run_statistics.h"
#include "scene_options.h"

namespace largesteps::tools {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Solver {
  std::string label;  // "paper", "multigrid", "multigrid xN"
  cloth::PcgSettings settings;
  int threads = 1;
};

struct BenchRun {
  Solver solver;
  int resolution = 0, particles = 0;
  cloth::Index slotCount = 0;
  engine::RunStatistics statistics;
  double msWallP95 = 0.0, msCpuP95 = 0.0;
  std::vector<SolveCheck> checks;
  double worstError = 0.0;
  double bytesPerIteration = 0.0;
  cloth::Vector positions, velocities;  // the final state
  std::string failure;                  // empty: the run is good
  bool failed() const { return !failure.empty(); }
  // Wall-clock ms per CG iteration of the re-solves; NaN when none iterated.
  double msPerIteration() const {
    double ms = 0.0;
    long iterations = 0;
    for (const SolveCheck& c : checks) ms += c.ms, iterations += c.iterations;
    return iterations > 0 ? ms / static_cast<double>(iterations) : kNaN;
  }
};

struct BenchOptions {
  samples::SceneOptions scene;
  std::vector<int> resolutions;
  int frames = 60;
  int threads = 0;
  double strainBound = 0.01;
  bool eigen = false;
  std::string jsonPath = "output/bench.json";
  // The contact scenes (contact_bench.h): resolutions, frames, and whether to skip the
  // solver comparison and run them alone.
  std::vector<int> contactResolutions;
  int contactFrames = 60;
  bool contactOnly = false;
  bool contact = true;
  // The hammock's boxes (coupling_bench.h): frames, and whether to run only them.
  int couplingFrames = 300;  // 10 s: the hammock's sag mode takes seconds to die out
  int couplingResolution = 24;
  bool couplingOnly = false;
  bool kernels = false;  // the element kernels alone (kernel_bench.h)
};

BenchRun benchOne(const BenchOptions& bench, int resolution, const Solver& solver) {
  samples::SceneOptions options = bench.scene;
  options.resolution = resolution;
  options.frames = bench.frames;
  options.cloth.solver = solver.settings;
  options.cloth.threads = solver.threads;
  engine::Scene scene = samples::buildHangingSheet(options);
  cloth::Cloth& cloth = scene.loop->components().front()->cloth();
  auto* implicit = dynamic_cast<cloth::ImplicitEuler*>(&cloth.integrator());
  if (implicit == nullptr) throw std::logic_error("bench needs the implicit integrator");
  BenchRun run;
  run.solver = solver;
  run.resolution = resolution;
  run.particles = cloth.asset().particleCount();
  SolveChecker checker(solver.settings, solver.threads, bench.eigen);
  engine::RunRecorder recorder;
  std::vector<double> wall, cpu;
  const int checkEvery = std::max(1, scene.frames / 3);
  for (int frame = 1; frame <= scene.frames; ++frame) {
    const cloth::FrameProfile profile = scene.loop->tick().components.front().profile;
    recorder.record(profile, false);
    wall.push_back(profile.msTotal);
    cpu.push_back(profile.cpuMsTotal);
    if (frame % checkEvery == 0) run.checks.push_back(checker.check(*implicit, cloth));
  }
  run.statistics = recorder.statistics();
  run.msWallP95 = engine::quantile(wall, 0.95);
  run.msCpuP95 = engine::quantile(cpu, 0.95);
  run.slotCount = implicit->lastMatrix().pattern().slotCount();
  run.bytesPerIteration = checker.bytesPerIteration();
  for (const SolveCheck& c : run.checks) {
    run.worstError = std::isnan(c.error) ? kNaN : std::max(run.worstError, c.error);
  }
  run.positions = cloth.state().positions;
  run.velocities = cloth.state().velocities;
  const engine::RunStatistics& s = run.statistics;
  char reason[160] = "";
  if (s.failedFrames > 0) {
    std::snprintf(reason, sizeof reason, "%d failed frames", s.failedFrames);
  } else if (!run.positions.allFinite() || !run.velocities.allFinite()) {
    std::snprintf(reason, sizeof reason, "non-finite state");
  } else if (!(s.finalStrain <= bench.strainBound)) {
    std::snprintf(reason, sizeof reason, "final strain %.4f over the bound %g", s.finalStrain,
                  bench.strainBound);
  }
  run.failure = reason;
  return run;
}

// A timing figure, or "-" for a failed run (its times are not comparable).
std::string timing(double ms, bool failed, const char* format = "%.3f") {
  if (failed || std::isnan(ms)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, format, ms);
  return text;
}

nlohmann::json number(double value, bool valid = true) {
  return valid && std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

BenchOptions parseBenchOptions(const std::vector<std::string>& list) {
  ArgumentList arguments("bench", list);
  RunConditions conditions;
  BenchOptions bench;
  while (!arguments.done()) {
    const std::string flag = arguments.take();
    if (flag == "--json") {
      bench.jsonPath = arguments.value(flag);
    } else if (flag == "--res") {
      bench.resolutions.push_back(arguments.wholeNumber(flag, 3, 256));
    } else if (flag == "--frames") {
      bench.frames = arguments.wholeNumber(flag, 1, 100000);
    } else if (flag == "--threads") {
      bench.threads = arguments.wholeNumber(flag, 0, 256);
    } else if (flag == "--strain-bound") {
      bench.strainBound = arguments.number(flag, 1e-9, 100.0);
    } else if (flag == "--contact-res") {
      bench.contactResolutions.push_back(arguments.wholeNumber(flag, 3, 256));
    } else if (flag == "--contact-frames") {
      bench.contactFrames = arguments.wholeNumber(flag, 1, 9999);
    } else if (flag == "--contact-only") {
      bench.contactOnly = true;
    } else if (flag == "--coupling-only") {
      bench.couplingOnly = true;
    } else if (flag == "--coupling-res") {
      bench.couplingResolution = arguments.wholeNumber(flag, 3, 256);
    } else if (flag == "--coupling-frames") {
      bench.couplingFrames = arguments.wholeNumber(flag, 31, 9999);
    } else if (flag == "--no-contact") {
      bench.contact = false;
    } else if (flag == "--kernels") {
      bench.kernels = true;
    } else if (flag == "--eigen") {
      bench.eigen = true;
    } else if (flag == "--preconditioner" || flag == "--stopping" || flag == "--paper-solver") {
      arguments.fail(flag + " is not a bench flag: the bench runs both solvers itself");
    } else if (flag == "--budget" || flag == "--hitch" || flag == "--work-clock") {
      arguments.fail(flag + " is not a bench flag: `largesteps budget` runs the budget bench");
    } else if (!parseSceneFlag(flag, arguments, bench.scene, conditions)) {
      arguments.fail("unknown argument '" + flag + "'");
    }
  }
  // Strain limiting's bounds go to the bench's sheets like any other material setting.
  if (conditions.maxStretch) bench.scene.cloth.material.maxStretch = *conditions.maxStretch;
  if (conditions.maxCompression)
    bench.scene.cloth.material.maxCompression = *conditions.maxCompression;
  if (bench.scene.cloth.integrator != cloth::IntegratorKind::ImplicitEuler) {
    arguments.fail("--integrator: the bench times the implicit integrator's solvers only");
  }
  if (bench.resolutions.empty()) bench.resolutions = {16, 32, 64, 128};
  if (bench.contactResolutions.empty()) bench.contactResolutions = {32, 64, 128};
  return bench;
}

}  // namespace

int benchCommand(const std::vector<std::string>& list) {
  const BenchOptions bench = parseBenchOptions(list);
  if (bench.kernels) {
    runKernelBench();
    return 0;
  }
  {
    // Find out now, not after minutes of benchmarking, that the JSON cannot be written.
    const std::filesystem::path parent = std::filesystem::path(bench.jsonPath).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    std::ofstream probe(bench.jsonPath, std::ios::app);
    if (!probe) throw std::runtime_error("cannot write " + bench.jsonPath);
  }
  // The user's --tolerance, --warm-start and --max-iterations go to the multigrid runs; the
  // paper run keeps the paper's rule and tolerance (and takes the other two).
  const int threads = cloth::resolveThreadCount(bench.threads);
  Solver paper{"paper", cloth::PcgSettings::paper(), 1};
  paper.settings.warmStart = bench.scene.cloth.solver.warmStart;
  paper.settings.maxIterations = bench.scene.cloth.solver.maxIterations;
  Solver multigrid{"multigrid", bench.scene.cloth.solver, 1};
  multigrid.settings.preconditioner = cloth::Preconditioner::Multigrid;
  multigrid.settings.stoppingRule = cloth::StoppingRule::EnergyError;
  Solver parallel{"multigrid x" + std::to_string(threads), multigrid.settings, threads};
  std::vector<Solver> solvers = {paper, multigrid};
  if (threads > 1) solvers.push_back(parallel);

  samples::SceneOptions couplingScene = bench.scene;
  couplingScene.resolution = bench.couplingResolution;
  const std::vector<double> masses = {0.05, 0.2, 1.0, 10.0, 50.0};
  if (bench.contactOnly || bench.couplingOnly) {
    nlohmann::json json;
    bool good = true;
    if (bench.contactOnly) {
      json["contact_runs"] = nlohmann::json::array();
      good = runContactBench(bench.scene, bench.contactResolutions, bench.contactFrames,
                             json["contact_runs"]);
    }
    json["coupling_runs"] = nlohmann::json::array();
    good = runCouplingBench(couplingScene, masses, bench.couplingFrames, json["coupling_runs"]) &&
           good;
    std::ofstream file(bench.jsonPath);
    file << json.dump(2) << "\n";
    if (!file) throw std::runtime_error("cannot write " + bench.jsonPath);
    std::printf("wrote %s\n", bench.jsonPath.c_str());
    return good ? 0 : 1;
  }
  const int checkEvery = std::max(1, bench.frames / 3);
  std::printf("largesteps bench: hanging-sheet, %d frames at %g fps; N = %d threads for the "
              "parallel run (%d on this machine; none when N = 1)\n",
              bench.frames, bench.scene.framesPerSecond > 0 ? bench.scene.framesPerSecond : 30.0,
              threads, cloth::hardwareThreadCount());
  std::printf("  paper:     block-Jacobi filtered PCG, residual rule, tolerance %g\n",
              paper.settings.tolerance);
  std::printf("  multigrid: multigrid prefiltered PCG, error rule, tolerance %g\n",
              multigrid.settings.tolerance);
  std::printf("  dv checked every %d frames against an exact solve; a run fails on a failed "
              "frame, a non-finite state or a final strain over %g\n\n",
              checkEvery, bench.strainBound);
  std::printf("%-13s %4s %9s %9s %9s %9s %7s %7s %8s %8s %8s %7s %7s %s\n", "solver", "res",
              "particles", "wall med", "wall p95", "cpu med", "steps/f", "cg/step", "forces",
              "assembly", "solve", "dv err", "strain", "status");
  std::vector<BenchRun> runs;
  bool anyFailed = false;
  for (int resolution : bench.resolutions) {
    for (const Solver& solver : solvers) {
      runs.push_back(benchOne(bench, resolution, solver));
      const BenchRun& run = runs.back();
      const engine::RunStatistics& s = run.statistics;
      const bool failed = run.failed();
      anyFailed = anyFailed || failed;
      std::printf("%-13s %4d %9d %9s %9s %9s %7.2f %7.1f %8s %8s %8s %7s %7.4f %s\n",
                  solver.label.c_str(), resolution, run.particles,
                  timing(s.msWallMedian, failed).c_str(), timing(run.msWallP95, failed).c_str(),
                  timing(s.msMedian, failed).c_str(), s.stepsPerFrame(), s.cgIterationsPerStep(),
                  timing(s.msForcesMedian, failed).c_str(),
                  timing(s.msAssemblyMedian, failed).c_str(),
                  timing(s.msSolveMedian, failed).c_str(),
                  timing(100.0 * run.worstError, false, "%.2f%%").c_str(), s.finalStrain,
                  failed ? ("FAILED: " + run.failure).c_str() : "ok");
      std::fflush(stdout);
    }
  }
  auto find = [&](int resolution, const std::string& label) -> const BenchRun* {
    for (const BenchRun& run : runs) {
      if (run.resolution == resolution && run.solver.label == label) return &run;
    }
    return nullptr;
  };
  auto wallMedian = [](const BenchRun* run) {
    return run != nullptr && !run->failed() ? run->statistics.msWallMedian : kNaN;
  };

  // Speed-ups and the thread-count check.
  nlohmann::json json;
  bool anyDifferent = false;
  std::printf("\nspeed-ups (wall-clock median ms/frame):\n%5s %16s %20s   %s\n", "res",
              "paper/multigrid", ("multigrid 1/" + std::to_string(threads) + " thr").c_str(),
              "final state, 1 vs N threads");
  for (int resolution : bench.resolutions) {
    const BenchRun* one = find(resolution, multigrid.label);
    const BenchRun* many = threads > 1 ? find(resolution, parallel.label) : nullptr;
    const double overPaper = wallMedian(find(resolution, paper.label)) / wallMedian(one);
    const double overThreads = many != nullptr ? wallMedian(one) / wallMedian(many) : kNaN;
    std::string identical = "n/a (1 thread)";
    if (many != nullptr) {
      const bool same = one->positions == many->positions && one->velocities == many->velocities;
      anyDifferent = anyDifferent || !same;
      identical = same ? "identical" : "DIFFERENT";
    }
    std::printf("%5d %16s %20s   %s\n", resolution, timing(overPaper, false, "%.2fx").c_str(),
                timing(overThreads, false, "%.2fx").c_str(), identical.c_str());
    json["speedups"].push_back({{"res", resolution},
                                {"paper_over_multigrid", number(overPaper)},
                                {"multigrid_1_over_n_threads", number(overThreads)},
                                {"threads", threads},
                                {"final_state", identical}});
  }

  // Bandwidth, and what a CG iteration costs against it.
  cloth::Index largestSlots = 0;
  for (const BenchRun& run : runs) largestSlots = std::max(largestSlots, run.slotCount);
  const auto cacheBytes = static_cast<std::size_t>(72) * static_cast<std::size_t>(largestSlots);
  const std::size_t memoryBytes = 256000000;  // far beyond any cache
  const double cacheBandwidth = triadBandwidth(cacheBytes, 10);
  const double memoryBandwidth = triadBandwidth(memoryBytes, 10);
  std::printf("\ntriad a = b + s c, 1 thread, best of 10, 24 bytes an element: %.1f GB/s with "
              "%.1f MB (the largest matrix's values), %.1f GB/s with %.0f MB\n",
              cacheBandwidth, static_cast<double>(cacheBytes) / 1e6, memoryBandwidth,
              static_cast<double>(memoryBytes) / 1e6);
  json["bandwidth"] = {{"cache_working_set_bytes", cacheBytes},
                       {"cache_gb_per_s", cacheBandwidth},
                       {"memory_working_set_bytes", memoryBytes},
                       {"memory_gb_per_s", memoryBandwidth}};
  std::printf("per CG iteration (multigrid, 1 thread, the timed re-solves of the checks):\n"
              "%5s %9s %9s %9s %9s %13s %13s\n", "res", "MB/iter", "ms/iter", "floor ms",
              "ms/floor", "mem floor ms", "ms/mem floor");
  for (int resolution : bench.resolutions) {
    const BenchRun* run = find(resolution, multigrid.label);
    const double ms = run->failed() ? kNaN : run->msPerIteration();
    const double floor = run->bytesPerIteration / (cacheBandwidth * 1e9) * 1e3;
    const double memoryFloor = run->bytesPerIteration / (memoryBandwidth * 1e9) * 1e3;
    std::printf("%5d %9.2f %9s %9.4f %9s %13.4f %13s\n", resolution, run->bytesPerIteration / 1e6,
                timing(ms, false, "%.4f").c_str(), floor, timing(ms / floor, false, "%.2f").c_str(),
                memoryFloor, timing(ms / memoryFloor, false, "%.2f").c_str());
    json["per_cg_iteration"].push_back({{"res", resolution},
                                        {"bytes", run->bytesPerIteration},
                                        {"ms", number(ms)},
                                        {"floor_ms", number(floor)},
                                        {"ms_over_floor", number(ms / floor)},
                                        {"memory_floor_ms", number(memoryFloor)},
                                        {"ms_over_memory_floor", number(ms / memoryFloor)}});
  }

  // Exponents of wall ms per frame against particles.
  std::printf("\nfitted exponent of wall ms/frame against particles:");
  for (const Solver* solver : {&paper, &multigrid}) {
    std::vector<double> particles, ms;
    for (const BenchRun& run : runs) {
      if (run.solver.label != solver->label) continue;
      particles.push_back(run.particles);
      ms.push_back(wallMedian(&run));
    }
    const double exponent = fittedExponent(particles, ms);
    std::printf(" %s %s", solver->label.c_str(), timing(exponent, false, "%.3f").c_str());
    json["fitted_exponent"][solver->label] = number(exponent);
  }
  std::printf("%s\n", bench.resolutions.size() < 2 ? " (needs two sizes)" : "");

  if (bench.eigen) {
    std::printf("\nEigen's ConjugateGradient on the checked systems, to the residual ours "
                "reached (1-thread runs):\n%-13s %4s %9s %8s %9s %8s %10s\n", "solver", "res",
                "ours ms", "iters", "eigen ms", "iters", "eigen/ours");
    for (const BenchRun& run : runs) {
      if (run.solver.threads != 1) continue;
      for (const SolveCheck& c : run.checks) {
        std::printf("%-13s %4d %9.3f %8d %9.3f %8d %10.2f\n", run.solver.label.c_str(),
                    run.resolution, c.ms, c.iterations, c.eigenMs, c.eigenIterations,
                    c.ms > 0 ? c.eigenMs / c.ms : 0.0);
      }
    }
  }
  std::printf(
      "\n(wall med, wall p95: wall-clock ms per frame, median and 95th percentile; cpu med: CPU "
      "ms of the stepping thread, which for the threaded run leaves out the other threads' work; "
      "the threaded run uses at most one thread per 8192 particles, so up to 64x64 it runs on "
      "one; "
      "forces, assembly, solve: median wall ms per frame of each stage; steps/f: accepted steps "
      "per frame; cg/step: CG iterations per attempted step; dv err: worst |dv - dv_exact| / "
      "|dv_exact| (2-norms) over the steps checked every %d frames, each re-solved from dv = z "
      "with the run's own solver, settings and threads and compared with a sparse Cholesky "
      "solve; strain: largest | |w| - 1 | after the last frame. A failed run's times are shown "
      "as -. Per CG iteration: the matrix bytes one iteration streams (the product and one "
      "multigrid cycle), the re-solves' wall ms over their iterations (the per-solve multigrid "
      "update included), and the floors that streaming those bytes at the triad's cache-sized "
      "and memory-sized bandwidths would take.)\n",
      checkEvery);

  json["scene"] = "hanging-sheet";
  json["frames"] = bench.frames;
  json["threads"] = threads;
  json["strain_bound"] = bench.strainBound;
  json["check_every_frames"] = checkEvery;
  for (const BenchRun& run : runs) {
    const engine::RunStatistics& s = run.statistics;
    const bool timed = !run.failed();
    const bool paperRun = run.solver.settings.preconditioner == cloth::Preconditioner::BlockJacobi;
    nlohmann::json entry = {
        {"solver", run.solver.label},
        {"threads", run.solver.threads},
        {"preconditioner", paperRun ? "block-jacobi" : "multigrid"},
        {"stopping_rule", paperRun ? "residual" : "error"},
        {"tolerance", run.solver.settings.tolerance},
        {"res", run.resolution},
        {"particles", run.particles},
        {"frames", s.frames},
        {"ms_per_frame_wall_median", number(s.msWallMedian, timed)},
        {"ms_per_frame_wall_p95", number(run.msWallP95, timed)},
        {"ms_per_frame_cpu_median", number(s.msMedian, timed)},
        {"ms_per_frame_cpu_p95", number(run.msCpuP95, timed)},
        {"ms_forces_median", number(s.msForcesMedian, timed)},
        {"ms_assembly_median", number(s.msAssemblyMedian, timed)},
        {"ms_solve_median", number(s.msSolveMedian, timed)},
        {"steps_per_frame", s.stepsPerFrame()},
        {"rejected", s.rejected},
        {"failed_frames", s.failedFrames},
        {"cg_iterations_per_step", s.cgIterationsPerStep()},
        {"worst_dv_error", number(run.worstError)},
        {"bytes_per_cg_iteration", number(run.bytesPerIteration, !paperRun)},
        {"ms_per_cg_iteration", number(run.msPerIteration(), timed)},
        {"final_strain", number(s.finalStrain)},
        {"peak_strain", number(s.peakStrain)},
        {"failed", run.failed()},
        {"failure", run.failure}};
    for (const SolveCheck& c : run.checks) {
      nlohmann::json check = {{"dv_error", number(c.error)}, {"iterations", c.iterations},
                              {"ms", c.ms}, {"converged", c.converged}};
      if (bench.eigen) {
        check["residual"] = c.residual;
        check["eigen_cg_ms"] = c.eigenMs;
        check["eigen_cg_iterations"] = c.eigenIterations;
      }
      entry["dv_checks"].push_back(check);
    }
    json["runs"].push_back(entry);
  }
  if (bench.contact) {
    json["contact_runs"] = nlohmann::json::array();
    anyFailed = !runContactBench(bench.scene, bench.contactResolutions, bench.contactFrames,
                                 json["contact_runs"]) ||
                anyFailed;
    json["coupling_runs"] = nlohmann::json::array();
    anyFailed = !runCouplingBench(couplingScene, masses, bench.couplingFrames,
                                  json["coupling_runs"]) ||
                anyFailed;
  }
  std::ofstream file(bench.jsonPath);
  if (!file) throw std::runtime_error("cannot write " + bench.jsonPath);
  file << json.dump(2) << "\n";
  file.close();
  if (!file) throw std::runtime_error("cannot write " + bench.jsonPath);
  std::printf("wrote %s\n", bench.jsonPath.c_str());
  return anyFailed || anyDifferent ? 1 : 0;
}

}  // namespace largesteps::tools
