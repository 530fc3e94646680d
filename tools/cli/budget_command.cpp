// largesteps budget: the frame budget's benchmark (cloth/frame_budget.h). Each sample runs
// without a budget and with the budget a game would give it, on one thread, and the table says
// what the budget kept (median, p99 and worst CPU ms after the first frame, frames over), what
// held (strain, penetrations, failed frames) and what it cost in accuracy (the RMS distance of
// the vertices from the unbudgeted run at the same frames, over the cloth's size). Then a
// 250 ms hitch in the middle of the budgeted cape, and the step counts the issue asks for.
// Figures, not pass or fail: the machine is shared, so compare within one run.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "largesteps/engine/run_statistics.h"
#include "scene_loading.h"

namespace largesteps::tools {
namespace {

struct BudgetCase {
  std::string name;   // for the table
  std::string scene;  // a built-in scene or a scene file
  int resolution = 32;
  double budgetMs = 0.0;
  // For built-in scenes (a scene file says its own).
  cloth::BendModel bendModel = cloth::BendModel::Angle;
};

struct BudgetOptions {
  int frames = 0;  // 0: each scene's own
  std::string json = "output/budget.json";
  int hitchFrame = 60;
  double hitchMs = 250.0;
  // The budgeted runs read this work clock instead of the CPU clock (--work-clock A:I): their
  // frames over the budget are then the same on any machine.
  std::optional<std::pair<double, double>> workClock;
};

// One run: every frame's profile and the cloth's positions after it.
struct Trace {
  std::vector<cloth::FrameProfile> frames;
  std::vector<cloth::Vector> positions;
  double size = 1.0;  // m, the diagonal of the cloth's rest bounding box
};

Trace runTrace(const BudgetCase& c, double budgetMs, int frames,
               std::vector<std::pair<int, double>> hitches = {},
               std::optional<std::pair<double, double>> workClock = {}) {
  samples::SceneOptions options;
  options.resolution = c.resolution;
  options.frames = frames;
  options.cloth.threads = 1;
  options.cloth.material.bendModel = c.bendModel;
  RunConditions conditions;
  conditions.budgetMs = budgetMs;
  conditions.threads = 1;
  conditions.hitches = std::move(hitches);
  if (budgetMs > 0.0) conditions.workClock = workClock;
  LoadedScene loaded = loadScene(c.scene, options, conditions);
  engine::Scene& scene = loaded.scene;
  const cloth::Cloth& cloth = scene.loop->components().front()->cloth();
  Trace trace;
  cloth::Vector3 low = cloth::Vector3::Constant(1e300), high = -low;
  for (const cloth::Vector3& x : cloth.asset().restPositions()) {
    low = low.cwiseMin(x);
    high = high.cwiseMax(x);
  }
  trace.size = (high - low).norm();
  for (int frame = 0; frame < scene.frames; ++frame) {
    trace.frames.push_back(scene.loop->tick().components.front().profile);
    trace.positions.push_back(cloth.state().positions);
  }
  return trace;
}

struct Figures {
  double median = 0, p99 = 0, worst = 0;  // CPU ms per frame, frames after the first
  // CPU ms of the frames that took one attempt (median): what one step costs on this machine
  // now, the least a budget can keep.
  double oneStep = 0;
  int over = 0, counted = 0;              // frames over the budget, after the first
  double maxStrain = 0, solveErrorMax = 0, stepsPerFrame = 0;
  int penetrations = 0, failed = 0, refused = 0;
  double rmsMean = 0, rmsMax = 0;  // over the cloth's size, against the unbudgeted run
};

Figures figuresOf(const Trace& run, const Trace* reference, int firstFrame = 1) {
  Figures f;
  std::vector<double> cpu, single;
  int steps = 0;
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const cloth::FrameProfile& p = run.frames[k];
    f.maxStrain = std::max(f.maxStrain, p.maxStrain);
    f.penetrations = std::max(f.penetrations, p.penetrations);
    f.failed += p.failed ? 1 : 0;
    steps += p.steps;
    if (static_cast<int>(k) < firstFrame) continue;
    cpu.push_back(p.cpuMsTotal);
    if (p.steps + p.rejected == 1) single.push_back(p.cpuMsTotal);
    ++f.counted;
    f.over += p.overBudget ? 1 : 0;
    f.solveErrorMax = std::max(f.solveErrorMax, p.solveErrorMax);
    f.refused += p.subdivisionsRefused + p.contactSolvesRefused;  // both the budget's refusals
    if (reference != nullptr && k < reference->positions.size()) {
      const cloth::Vector& a = run.positions[k];
      const cloth::Vector& b = reference->positions[k];
      const double rms = std::sqrt((a - b).squaredNorm() / double(a.size() / 3)) / run.size;
      f.rmsMean += rms;
      f.rmsMax = std::max(f.rmsMax, rms);
    }
  }
  if (f.counted > 0) f.rmsMean /= f.counted;
  f.median = engine::quantile(cpu, 0.5);
  f.p99 = engine::quantile(cpu, 0.99);
  f.worst = engine::quantile(cpu, 1.0);
  f.oneStep = engine::quantile(single, 0.5);
  f.stepsPerFrame = run.frames.empty() ? 0.0 : double(steps) / double(run.frames.size());
  return f;
}

void printRow(const std::string& name, double budget, const Figures& f) {
  std::printf("%-14s %6.2f %8.3f %8.3f %8.3f %8.3f %5d/%-4d %5.1f%% %7.4f %5d %6d %7.2f %8.3f "
              "%7d %9.2e %9.2e\n",
              name.c_str(), budget, f.median, f.p99, f.worst, f.oneStep, f.over, f.counted,
              f.counted > 0 ? 100.0 * (f.counted - f.over) / f.counted : 0.0, f.maxStrain,
              f.penetrations, f.failed, f.stepsPerFrame, f.solveErrorMax, f.refused, f.rmsMean,
              f.rmsMax);
}

nlohmann::json toJson(const std::string& name, double budget, const Figures& f) {
  return {{"case", name},        {"budget_ms", budget},        {"median_ms", f.median},
          {"p99_ms", f.p99},     {"max_ms", f.worst},          {"one_step_ms", f.oneStep},
          {"frames_over", f.over},
          {"frames", f.counted}, {"max_strain", f.maxStrain}, {"penetrations", f.penetrations},
          {"failed", f.failed},  {"steps_per_frame", f.stepsPerFrame},
          {"solve_error_max", f.solveErrorMax}, {"subdivisions_refused", f.refused},
          {"rms_mean", f.rmsMean}, {"rms_max", f.rmsMax}};
}

BudgetOptions parseBudgetOptions(const std::vector<std::string>& list) {
  ArgumentList arguments("budget", list);
  BudgetOptions options;
  while (!arguments.done()) {
    const std::string flag = arguments.take();
    if (flag == "--frames") {
      options.frames = arguments.wholeNumber(flag, 2, 100000);
    } else if (flag == "--json") {
      options.json = arguments.value(flag);
    } else if (flag == "--hitch-frame") {
      options.hitchFrame = arguments.wholeNumber(flag, 2, 100000);
    } else if (flag == "--hitch-ms") {
      options.hitchMs = arguments.number(flag, 1.0, 60000.0);
    } else if (flag == "--work-clock") {
      options.workClock = parseWorkClock(flag, arguments);
    } else {
      arguments.fail("unknown argument '" + flag + "' (see largesteps help)");
    }
  }
  return options;
}

}  // namespace

int budgetCommand(const std::vector<std::string>& list) {
  const BudgetOptions options = parseBudgetOptions(list);
  const std::string samplesDirectory = "samples/";
  const std::vector<BudgetCase> cases = {
      {"cape", samplesDirectory + "cape/cape.json", 0, 1.0},
      // The 1 ms is at or below what one step of the cape costs here (0.85-1.33 ms at
      // the three iterations the budget allows, as the machine's speed varies): a budget with
      // room for the noise of the machine's clock shows what the controller keeps.
      {"cape", samplesDirectory + "cape/cape.json", 0, 1.5},
      {"flag", samplesDirectory + "flag/flag.json", 0, 1.0},
      {"skirt", samplesDirectory + "skirt/skirt.json", 0, 2.5},
      {"drape", samplesDirectory + "drape/drape.json", 0, 8.0},
      {"hanging 64", "hanging-sheet", 64, 10.0},
  };
  nlohmann::json json;
  std::printf("largesteps budget: each case without a budget (the reference) and with it, 1 thread; "
              "CPU ms per frame after the first; '1 step': the median of frames of one attempt\n");
  if (options.workClock)
    std::printf("the budgets read a work clock of %g ms an attempt and %g ms a CG iteration: "
                "'over' and 'kept' count by it, the ms columns are CPU time\n",
                options.workClock->first, options.workClock->second);
  std::printf("%-14s %6s %8s %8s %8s %8s %10s %6s %7s %5s %6s %7s %8s %7s %9s %9s\n", "case",
              "budget", "median", "p99", "max", "1 step", "over", "kept", "strain", "pen", "failed",
              "steps/f", "solve err", "refused", "rms mean", "rms max");
  bool sound = true;
  Figures capeFree;  // the first case's reference: the unbudgeted cape of the targets below
  Trace free;  // the unbudgeted reference, run once for the cases of one scene in a row
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const BudgetCase& c = cases[k];
    const bool newScene = k == 0 || cases[k - 1].scene != c.scene ||
                          cases[k - 1].resolution != c.resolution;
    if (newScene) {
      free = runTrace(c, 0.0, options.frames);
      const Figures reference = figuresOf(free, nullptr);
      if (k == 0) capeFree = reference;
      printRow(c.name, 0.0, reference);
      json["cases"].push_back(toJson(c.name, 0.0, reference));
    }
    const Trace kept = runTrace(c, c.budgetMs, options.frames, {}, options.workClock);
    const Figures budgeted = figuresOf(kept, &free);
    printRow(c.name, c.budgetMs, budgeted);
    json["cases"].push_back(toJson(c.name, c.budgetMs, budgeted));
    sound = sound && budgeted.failed == 0 && budgeted.penetrations == 0;
  }

  // A hitch: one frame of the budgeted cape lasts hitchMs of simulated time.
  const BudgetCase cape = cases.front();
  const int frame = options.hitchFrame;
  const Trace hitched =
      runTrace(cape, cape.budgetMs, options.frames, {{frame, 1e-3 * options.hitchMs}},
               options.workClock);
  if (frame <= static_cast<int>(hitched.frames.size())) {
    const cloth::FrameProfile& h = hitched.frames[frame - 1];
    Trace after = hitched;
    after.frames.erase(after.frames.begin(), after.frames.begin() + (frame - 1));
    after.positions.erase(after.positions.begin(), after.positions.begin() + (frame - 1));
    const Figures rest = figuresOf(after, nullptr, 1);
    std::printf("\nhitch: frame %d of the cape lasts %.0f ms, budget %.2f ms: that frame %.3f ms CPU, "
                "%d steps, %d rejected, solve error %.3f, strain %.4f, penetrations %d%s\n",
                frame, options.hitchMs, cape.budgetMs, h.cpuMsTotal, h.steps, h.rejected,
                h.solveErrorMax, h.maxStrain, h.penetrations, h.failed ? ", FAILED" : "");
    std::printf("       the frames after it: worst strain %.4f, penetrations %d, failed %d, median "
                "%.3f ms, max %.3f ms\n",
                rest.maxStrain, rest.penetrations, rest.failed, rest.median, rest.worst);
    json["hitch"] = {{"frame", frame},           {"hitch_ms", options.hitchMs},
                     {"frame_cpu_ms", h.cpuMsTotal}, {"frame_strain", h.maxStrain},
                     {"frame_penetrations", h.penetrations}, {"after", toJson("after", cape.budgetMs, rest)}};
    sound = sound && !h.failed && rest.failed == 0 && rest.penetrations == 0;
  }

  // Unbudgeted costs and step counts (the cape's from its reference run above).
  const Figures sheet =
      figuresOf(runTrace({"hanging 32", "hanging-sheet", 32, 0.0}, 0.0, options.frames), nullptr);
  const Figures quadraticSheet = figuresOf(
      runTrace({"hanging 32", "hanging-sheet", 32, 0.0, cloth::BendModel::Quadratic}, 0.0,
               options.frames),
      nullptr);
  const Trace sphere = runTrace({"drape-sphere 128", "drape-sphere", 128, 0.0}, 0.0, 60);
  const Trace drape = runTrace({"drape", samplesDirectory + "drape/drape.json", 0, 0.0}, 0.0, 0);
  int restSteps = 0, restFrames = 0;
  for (std::size_t k = drape.frames.size() >= 30 ? drape.frames.size() - 30 : 0;
       k < drape.frames.size(); ++k, ++restFrames)
    restSteps += drape.frames[k].steps;
  const Figures sphereFigures = figuresOf(sphere, nullptr);
  std::printf("\nunbudgeted: cape median %.3f ms; hanging-sheet 32x32 median %.3f ms (%.3f with "
              "the quadratic bend energy); drape-sphere 128x128 %.2f steps a frame (60 frames); "
              "the drape sample at rest %.2f steps a frame (its last 30 frames)\n",
              capeFree.median, sheet.median, quadraticSheet.median, sphereFigures.stepsPerFrame,
              restFrames > 0 ? double(restSteps) / restFrames : 0.0);
  json["unbudgeted"] = {{"cape_median_ms", capeFree.median}, {"sheet32_median_ms", sheet.median},
                        {"sheet32_quadratic_bend_median_ms", quadraticSheet.median},
                        {"drape_sphere_128_steps", sphereFigures.stepsPerFrame},
                        {"drape_rest_steps", restFrames > 0 ? double(restSteps) / restFrames : 0.0}};
  const std::filesystem::path path(options.json);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << json.dump(2) << "\n";
  std::printf("json: %s\n", options.json.c_str());
  return sound ? 0 : 1;
}

}  // namespace largesteps::tools
