// largesteps: run and benchmark cloth scenes headless.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "arguments.h"
#include "commands.h"
#include "largesteps/engine/scene_builder.h"
#include "largesteps/engine/scene_file.h"
#include "scene_options.h"
#include "scenes/built_in_scenes.h"

namespace {

void printUsage(std::FILE* stream) {
  std::fprintf(stream,
               "usage:\n"
               "  largesteps run SCENE [--res N] [--frames N] [--fps F] [--out DIR] [--obj]\n"
               "                 [--no-render] [--size WxH (the scene's, 1280x720)]\n"
               "                 [--integrator implicit|explicit] [--stiffness-scale S]\n"
               "                 [--tolerance T] [--stretch-limit L] [--quiet]\n"
               "                 [--threads N] [--preconditioner block-jacobi|multigrid]\n"
               "                 [--stopping residual|error] [--paper-solver]\n"
               "                 [--snapshot-at N]... (write DIR/snapshot_NNNN.lss after frame N)\n"
               "                 [--resume FILE] (continue from a snapshot: frames N+1 on)\n"
               "  largesteps bench [--json FILE (default output/bench.json)] [--frames N (60)]\n"
               "                 [--res N]... (16 32 64 128) [--threads N (every core)]\n"
               "                 [--strain-bound S (0.01)] [--eigen] [scene flags]\n"
               "      runs the paper's solver and multigrid on 1 thread and multigrid on N; sets\n"
               "      the solver and threads itself (--tolerance goes to the multigrid runs);\n"
               "      then drape-sphere and fold with and without self-contact:\n"
               "                 [--contact-res N]... (32 64 128) [--contact-frames N (60)]\n"
               "                 [--contact-only] [--no-contact]\n"
               "      and the hammock holding boxes of 0.05 to 50 kg:\n"
               "                 [--coupling-res N (24)] [--coupling-frames N (300)] [--coupling-only]\n"
               "  largesteps tolerance [--res N]... (32 64 128) [--frames N (60)]\n"
               "      error of dv against exact solves, and cost, across solver tolerances\n"
               "  largesteps profile SCENE [scene flags] [--out DIR] [--worst N (5)] [--no-chart]\n"
               "      runs without rendering; prints median, p95 and p99 ms per frame of every\n"
               "      stage and the worst frames, writes stats.csv and frame_times.png\n"
               "  largesteps budget [--frames N (each scene's)] [--json FILE (output/budget.json)]\n"
               "                 [--hitch-frame N (60)] [--hitch-ms MS (250)] [--work-clock A:I]\n"
               "      the frame budget's benchmark, from the repository's root: the samples with\n"
               "      and without a budget, a hitch in the budgeted cape, step counts\n"
               "  largesteps help\n"
               "scene flags (run, profile and bench; --budget, --hitch and --work-clock not for\n"
               "bench):\n%s"
               "SCENE is a built-in scene or a scene file (.json, docs/scene_format.md).\n"
               "scenes:\n",
               largesteps::tools::kSceneFlagsHelp);
  for (const auto& scene : largesteps::samples::builtInScenes()) {
    std::fprintf(stream, "  %-14s %s\n", scene.name.c_str(), scene.description.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> arguments(argv + 1, argv + argc);
  if (arguments.empty()) {
    printUsage(stderr);
    return 2;
  }
  const std::string command = arguments.front();
  arguments.erase(arguments.begin());
  try {
    if (command == "run") return largesteps::tools::runCommand(arguments);
    if (command == "bench") return largesteps::tools::benchCommand(arguments);
    if (command == "tolerance") return largesteps::tools::toleranceCommand(arguments);
    if (command == "profile") return largesteps::tools::profileCommand(arguments);
    if (command == "budget") return largesteps::tools::budgetCommand(arguments);
    if (command == "help" || command == "--help" || command == "-h") {
      printUsage(stdout);
      return 0;
    }
    std::fprintf(stderr, "largesteps: unknown command '%s'\n", command.c_str());
    printUsage(stderr);
    return 2;
  } catch (const largesteps::tools::UsageError& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  } catch (const largesteps::engine::SceneFileError& error) {
    // A bad scene file: nothing was simulated and nothing written.
    std::fprintf(stderr, "largesteps %s: %s\n", command.c_str(), error.what());
    return 2;
  } catch (const largesteps::engine::SceneDescriptionError& error) {
    std::fprintf(stderr, "largesteps %s: %s\n", command.c_str(), error.what());
    return 2;
  } catch (const std::exception& error) {
    // Exit statuses: 0 fine, 1 the cloth could not be advanced, 2 bad arguments, 3 anything
    // else (a file that cannot be written, ...).
    std::fprintf(stderr, "largesteps %s: error: %s\n", command.c_str(), error.what());
    return 3;
  }
}
