// largesteps profile SCENE: run a scene without rendering and report where each frame's time
// went: median, 95th and 99th percentile ms per stage, the worst frames, and a chart.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "commands.h"
#include "frame_time_chart.h"
#include "largesteps/engine/frame_output.h"
#include "largesteps/engine/run_statistics.h"
#include "scene_loading.h"
#include "scene_options.h"

namespace largesteps::tools {
namespace {

struct ProfileOptions {
  std::string scene;
  samples::SceneOptions sceneOptions;
  RunConditions conditions;
  std::filesystem::path outputDirectory;
  int worstFrames = 5;
  bool chart = true;
};

ProfileOptions parseProfileOptions(const std::vector<std::string>& list) {
  ArgumentList arguments("profile", list);
  ProfileOptions options;
  while (!arguments.done()) {
    const std::string flag = arguments.take();
    if (parseSceneFlag(flag, arguments, options.sceneOptions, options.conditions)) continue;
    if (flag == "--out") {
      options.outputDirectory = arguments.value(flag);
    } else if (flag == "--worst") {
      options.worstFrames = arguments.wholeNumber(flag, 0, 1000);
    } else if (flag == "--no-chart") {
      options.chart = false;
    } else if (!flag.empty() && flag[0] != '-' && options.scene.empty()) {
      options.scene = flag;
    } else {
      arguments.fail("unknown argument '" + flag + "' (see largesteps help)");
    }
  }
  if (options.scene.empty()) arguments.fail("needs a SCENE (see largesteps help)");
  checkSceneExists(options.scene, arguments);
  if (options.outputDirectory.empty())
    options.outputDirectory = std::filesystem::path("output") / sceneStem(options.scene) / "profile";
  return options;
}

// One row of the stage table: a per-frame series and its percentiles.
struct Series {
  const char* name;
  std::vector<double> values;
};

void printSeries(const Series& series, double totalWall, bool shares) {
  const double sum = std::accumulate(series.values.begin(), series.values.end(), 0.0);
  // Counts print as whole numbers, times to the microsecond.
  const char* format = shares || totalWall < 0.0 ? "  %-16s %9.3f %9.3f %9.3f %9.3f"
                                                 : "  %-16s %9.0f %9.0f %9.0f %9.0f";
  std::printf(format, series.name,
              engine::quantile(series.values, 0.5), engine::quantile(series.values, 0.95),
              engine::quantile(series.values, 0.99), engine::quantile(series.values, 1.0));
  if (shares && totalWall > 0.0) std::printf(" %6.1f%%", 100.0 * sum / totalWall);
  std::printf("\n");
}

}  // namespace

int profileCommand(const std::vector<std::string>& list) {
  const ProfileOptions options = parseProfileOptions(list);
  LoadedScene loaded = loadScene(options.scene, options.sceneOptions, options.conditions);
  engine::Scene& scene = loaded.scene;
  std::filesystem::create_directories(options.outputDirectory);
  engine::StatsWriter stats(options.outputDirectory / "stats.csv");
  engine::RunRecorder recorder;
  for (int frame = 1; frame <= scene.frames; ++frame) {
    const engine::FrameRecord record = scene.loop->tick();
    const engine::ComponentFrame& first = record.components.front();
    recorder.record(first.profile, first.overBudget);
    stats.write(record);
  }
  const std::vector<cloth::FrameProfile>& frames = recorder.frames();
  const engine::RunStatistics statistics = recorder.statistics();

  // Stage series in wall-clock ms (the stage timers are wall-clock); "other" is what the
  // frame spent outside the named stages (step bookkeeping, stretch checks, contact release).
  Series cpu{"frame CPU", {}}, wall{"frame wall", {}}, forces{"forces", {}},
      assembly{"assembly", {}}, solve{"solve", {}}, integrate{"integrate", {}},
      limit{"strain limit", {}}, collide{"collide", {}}, other{"other", {}};
  Series steps{"steps", {}}, rejected{"rejected", {}}, iterations{"CG iterations", {}},
      contacts{"contacts", {}}, springs{"cloth springs", {}};
  // What the budget traded and what forced it over (frame_budget.h, step_profile.h).
  Series solveError{"solve error", {}}, refused{"subdiv. refused", {}},
      forced{"forced retries", {}}, resolves{"re-solves refused", {}}, cap{"iteration cap", {}}, strainBefore{"strain pre-limit", {}};
  for (const cloth::FrameProfile& f : frames) {
    cpu.values.push_back(f.cpuMsTotal);
    wall.values.push_back(f.msTotal);
    forces.values.push_back(f.msForces);
    assembly.values.push_back(f.msAssembly);
    solve.values.push_back(f.msSolve);
    integrate.values.push_back(f.msIntegrate);
    limit.values.push_back(f.msLimit);
    collide.values.push_back(f.msCollide);
    other.values.push_back(std::max(0.0, f.msTotal - f.msForces - f.msAssembly - f.msSolve -
                                             f.msIntegrate - f.msLimit - f.msCollide));
    steps.values.push_back(f.steps);
    rejected.values.push_back(f.rejected);
    iterations.values.push_back(f.cgIterations);
    contacts.values.push_back(f.contacts);
    springs.values.push_back(f.selfContacts);
    solveError.values.push_back(f.solveErrorMax);
    refused.values.push_back(f.subdivisionsRefused);
    forced.values.push_back(f.forcedRetries);
    resolves.values.push_back(f.contactSolvesRefused);
    cap.values.push_back(f.iterationCap);
    strainBefore.values.push_back(f.strainBeforeLimitMax);
  }
  const cloth::Cloth& cloth = scene.loop->components().front()->cloth();
  std::printf("largesteps profile %s: %d frames at %g fps, %d particles, %s, no rendering\n",
              scene.name.c_str(), statistics.frames, 1.0 / scene.loop->framePeriod(),
              cloth.asset().particleCount(),
              cloth.settings().threads > 0
                  ? (std::to_string(cloth.settings().threads) + " thread(s)").c_str()
                  : "every core");
  std::printf("  %-16s %9s %9s %9s %9s %7s\n", "ms per frame", "median", "p95", "p99", "max",
              "share");
  for (const Series* series : {&cpu, &wall})
    printSeries(*series, -1.0, false);
  for (const Series* series : {&forces, &assembly, &solve, &integrate, &limit, &collide, &other})
    printSeries(*series, statistics.msWallTotal, true);
  std::printf("  %-16s %9s %9s %9s %9s\n", "per frame", "median", "p95", "p99", "max");
  for (const Series* series :
       {&steps, &rejected, &iterations, &contacts, &springs, &cap, &refused, &resolves, &forced})
    printSeries(*series, 0.0, false);
  for (const Series* series : {&strainBefore, &solveError})
    printSeries(*series, -1.0, false);
  if (!frames.empty() && frames.front().budgetMs > 0.0) {
    int over = 0, overForced = 0;
    for (const cloth::FrameProfile& f : frames) {
      if (!f.overBudget) continue;
      ++over;
      if (f.forcedRetries > 0) ++overForced;
    }
    std::printf("  budget %.3f ms: %d of %zu frames over it (%d of them after retries it never "
                "trades)\n",
                frames.front().budgetMs, over, frames.size(), overForced);
    // The least a budget can keep: one step at the fewest iterations it allows, as the
    // budget's own model has it at the end of the run.
    const cloth::StepCostModel& model = cloth.budget().model();
    if (model.trained()) {
      const int fewest = cloth.settings().budget.minimumIterations;
      const double step = model.predict(fewest);
      std::printf("  one step at %d CG iterations costs %.3f ms by the budget's clock (fixed %.3f, "
                  "%.3f an iteration)%s\n",
                  fewest, step, model.fixedMs(), model.iterationMs(),
                  step > frames.front().budgetMs ? ": more than the budget, which cannot be kept"
                                                 : "");
    }
  }

  // The worst frames by wall-clock time, with what they did.
  std::vector<std::size_t> order(frames.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return frames[a].msTotal > frames[b].msTotal;
  });
  const std::size_t worst = std::min<std::size_t>(order.size(), options.worstFrames);
  if (worst > 0) std::printf("  worst frames (wall ms):\n");
  for (std::size_t k = 0; k < worst; ++k) {
    const cloth::FrameProfile& f = frames[order[k]];
    std::printf("    frame %4zu %9.3f  solve %.3f, collide %.3f, forces %.3f; %d steps, %d "
                "rejected (%d forced), %d CG iterations, %d contacts\n",
                order[k] + 1, f.msTotal, f.msSolve, f.msCollide, f.msForces, f.steps, f.rejected,
                f.forcedRetries, f.cgIterations, f.contacts);
  }
  if (options.chart) {
    const ChartResult chart =
        writeFrameTimeChart(frames, options.outputDirectory, scene.name + " frame times");
    std::printf("  chart            %s\n", chart.message.c_str());
  }
  std::printf("  output           %s\n", (options.outputDirectory / "stats.csv").string().c_str());
  return statistics.failedFrames > 0 ? 1 : 0;
}

}  // namespace largesteps::tools
