// largesteps run SCENE: simulate a built-in scene headless, write stats.csv (and OBJs), print a
// summary.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "largesteps/engine/frame_output.h"
#include "largesteps/engine/run_statistics.h"
#include "largesteps/engine/scene_snapshot.h"
#include "frame_rendering.h"
#include "progress_line.h"
#include "scene_loading.h"
#include "scene_options.h"

namespace largesteps::tools {
namespace {

struct RunOptions {
  std::string sceneName;
  samples::SceneOptions scene;
  RunConditions conditions;
  std::filesystem::path outputDirectory;
  bool writeObj = false;
  bool quiet = false;
  bool render = true;  // when the scene has a camera (every built-in scene and scene file has)
  int width = 0, height = 0;  // 0: the scene's size

  std::vector<int> snapshotAt;   // frames after which DIR/snapshot_NNNN.lss is written
  std::filesystem::path resume;  // a snapshot to continue from (empty: start at frame 1)
};

// --size WxH: each side 16 to 8192 pixels.
void parseSize(const std::string& flag, ArgumentList& arguments, RunOptions& options) {
  const std::string value = arguments.value(flag);
  int width = 0, height = 0;
  char end = 0;
  if (std::sscanf(value.c_str(), "%dx%d%c", &width, &height, &end) != 2 || width < 16 ||
      height < 16 || width > 8192 || height > 8192) {
    arguments.fail(flag + " expects WIDTHxHEIGHT, each 16 to 8192 pixels, got '" + value + "'");
  }
  options.width = width;
  options.height = height;
}

RunOptions parseRunOptions(const std::vector<std::string>& list) {
  ArgumentList arguments("run", list);
  RunOptions options;
  while (!arguments.done()) {
    const std::string flag = arguments.take();
    if (parseSceneFlag(flag, arguments, options.scene, options.conditions)) continue;
    if (flag == "--out") {
      options.outputDirectory = arguments.value(flag);
    } else if (flag == "--obj") {
      options.writeObj = true;
    } else if (flag == "--quiet") {
      options.quiet = true;
    } else if (flag == "--no-render") {
      options.render = false;
    } else if (flag == "--size") {
      parseSize(flag, arguments, options);
    } else if (flag == "--snapshot-at") {
      options.snapshotAt.push_back(arguments.wholeNumber(flag, 1, 1000000));
    } else if (flag == "--resume") {
      options.resume = arguments.value(flag);
    } else if (!flag.empty() && flag[0] != '-' && options.sceneName.empty()) {
      options.sceneName = flag;
    } else if (!flag.empty() && flag[0] != '-') {
      arguments.fail("takes one SCENE, got '" + options.sceneName + "' and '" + flag + "'");
    } else {
      arguments.fail("unknown argument '" + flag + "' (see largesteps help)");
    }
  }
  if (options.sceneName.empty()) arguments.fail("needs a SCENE (see largesteps help)");
  checkSceneExists(options.sceneName, arguments);
  if (options.outputDirectory.empty()) {
    options.outputDirectory = std::filesystem::path("output") / sceneStem(options.sceneName);
  }
  return options;
}

void printSummary(const engine::Scene& scene, const cloth::Cloth& cloth,
                  const engine::RunStatistics& s, const RunOptions& options) {
  const double period = scene.loop->framePeriod();
  std::printf("largesteps run %s: %d particles, %zu triangles, %s integrator\n",
              scene.name.c_str(), cloth.asset().particleCount(), cloth.asset().triangles().size(),
              cloth.integrator().name().c_str());
  std::printf("  frames        %d at %g fps (%g s simulated)\n", s.frames, 1.0 / period,
              s.frames * period);
  std::printf("  steps         %d accepted (%.2f per frame), %d rejected, %d at the floor\n",
              s.steps, s.stepsPerFrame(), s.rejected, s.stepsAtFloor);
  std::printf("  failed frames %d\n", s.failedFrames);
  std::printf("  CG            %.1f iterations per step\n", s.cgIterationsPerStep());
  std::printf("  ms per frame  median %.3f, p95 %.3f, max %.3f (CPU); median %.3f wall-clock\n",
              s.msMedian, s.msP95, s.msMax, s.msWallMedian);
  if (s.msWallTotal > 0.0) {
    const double wall = s.msWallTotal;
    std::printf("  time share    forces %.0f%%, assembly %.0f%%, solve %.0f%%, integrate %.0f%%, "
                "collide %.0f%%\n",
                100.0 * s.msForcesTotal / wall, 100.0 * s.msAssemblyTotal / wall,
                100.0 * s.msSolveTotal / wall, 100.0 * s.msIntegrateTotal / wall,
                100.0 * s.msCollideTotal / wall);
  }
  if (scene.world != nullptr || cloth.settings().contact.selfContact) {
    std::printf("  contact       up to %d particles on obstacles, %d cloth-cloth springs; %d steps "
                "halved for a crossing; penetrations %d\n",
                s.maxContacts, s.maxSelfContacts, s.crossingRejections, s.maxPenetrations);
  }
  std::printf("  strain        final %.4f, peak %.4f (largest | |w| - 1 |)\n", s.finalStrain,
              s.peakStrain);
  std::printf("  strain limit  %d steps corrected, largest strain before it %.4f\n",
              s.strainLimitedSteps, s.peakStrainBeforeLimit);
  if (s.budgetMs > 0.0) {
    std::printf("  budget        %.3f ms: %d frames over (worst %.3f ms); gave up: solves to %.3f "
                "estimated error, %d subdivisions refused\n",
                s.budgetMs, s.framesOverBudget, s.budgetMsUsedMax, s.solveErrorMax,
                s.subdivisionsRefused);
  }
  std::printf("  output        %s%s\n", (options.outputDirectory / "stats.csv").string().c_str(),
              options.writeObj ? " and frame_NNNN.obj" : "");
}

}  // namespace

int runCommand(const std::vector<std::string>& list) {
  const RunOptions options = parseRunOptions(list);
  LoadedScene loaded = loadScene(options.sceneName, options.scene, options.conditions);
  engine::Scene& scene = loaded.scene;
  // A resumed run covers the frames after the snapshot's; stats.csv and the OBJs keep the frame
  // numbers of the run it continues.
  if (!options.resume.empty()) {
    try {
      engine::loadSnapshot(scene, options.resume);
    } catch (const engine::SnapshotError& error) {
      // A snapshot that cannot be read or does not fit the scene is a bad argument (exit 2).
      throw UsageError(std::string("largesteps run: --resume: ") + error.what());
    }
  }
  const int firstFrame = scene.loop->frame() + 1;
  if (firstFrame > scene.frames) {
    throw UsageError("largesteps run: --resume " + options.resume.string() + " is at frame " +
                     std::to_string(firstFrame - 1) + ", the run has " +
                     std::to_string(scene.frames) + " frames: nothing is left to run");
  }
  for (const int frame : options.snapshotAt) {
    if (frame < firstFrame || frame > scene.frames) {
      throw UsageError("largesteps run: --snapshot-at " + std::to_string(frame) +
                       " is not a frame of this run (" + std::to_string(firstFrame) + " to " +
                       std::to_string(scene.frames) + ")");
    }
  }

  std::filesystem::create_directories(options.outputDirectory);
  engine::StatsWriter stats(options.outputDirectory / "stats.csv");
  if (options.writeObj) {
    // OBJs of an earlier, longer run in the same folder would be mistaken for this one's.
    for (const auto& entry : std::filesystem::directory_iterator(options.outputDirectory)) {
      const std::string name = entry.path().filename().string();
      // A resumed run keeps the OBJs of the frames before it.
      if (name.rfind("frame_", 0) == 0 && entry.path().extension() == ".obj" &&
          std::atoi(name.c_str() + 6) >= firstFrame) {
        std::filesystem::remove(entry.path());
      }
    }
  }
  std::unique_ptr<FrameRenderer> renderer;
  if (options.render) {
    const int width = options.width > 0 ? options.width : loaded.look.render.width;
    const int height = options.height > 0 ? options.height : loaded.look.render.height;
    renderer = std::make_unique<FrameRenderer>(loaded, width, height, options.outputDirectory);
  }
  ProgressLine progress(scene.frames, !options.quiet);
  engine::RunRecorder recorder;
  std::vector<double> renderMs;
  for (int frame = firstFrame; frame <= scene.frames; ++frame) {
    const engine::FrameRecord record = scene.loop->tick();
    const engine::ComponentFrame& first = record.components.front();
    recorder.record(first.profile, first.overBudget);
    const double msRender = renderer != nullptr ? renderer->render(frame) : 0.0;
    if (renderer != nullptr) renderMs.push_back(msRender);
    stats.write(record, msRender);
    if (options.writeObj) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.obj", frame);
      engine::writeObj(options.outputDirectory / name, *scene.loop);
    }
    if (std::find(options.snapshotAt.begin(), options.snapshotAt.end(), frame) !=
        options.snapshotAt.end()) {
      char name[32];
      std::snprintf(name, sizeof name, "snapshot_%04d.lss", frame);
      engine::saveSnapshot(scene, options.outputDirectory / name);
    }
    progress.update(frame, first.profile.msTotal + msRender);
  }
  progress.finish();
  const engine::RunStatistics statistics = recorder.statistics();
  if (!options.quiet) {
    printSummary(scene, scene.loop->components().front()->cloth(), statistics, options);
    if (renderer != nullptr) {
      std::printf("  rendering     %d frames of %dx%d, median %.1f ms a frame (apart from the "
                  "simulation), into frame_NNNN.png\n",
                  scene.frames, options.width > 0 ? options.width : loaded.look.render.width,
                  options.height > 0 ? options.height : loaded.look.render.height,
                  engine::quantile(renderMs, 0.5));
    }
  }
  if (renderer != nullptr) {
    if (options.quiet) {
      renderer->finish(sceneStem(options.sceneName), 1.0 / scene.loop->framePeriod(),
                       scene.frames, nullptr);
    } else {
      renderer->finish(sceneStem(options.sceneName), 1.0 / scene.loop->framePeriod(),
                       scene.frames, stdout);
    }
  }
  // A run whose cloth could not be advanced (a non-finite step at the floor) is a failure.
  return statistics.failedFrames > 0 ? 1 : 0;
}

}  // namespace largesteps::tools
