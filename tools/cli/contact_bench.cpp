#include "contact_bench.h"

#include <cstdio>
#include <string>

#include "largesteps/engine/run_statistics.h"

namespace largesteps::tools {
namespace {

struct ContactRun {
  std::string scene;
  bool selfContact = false;
  int resolution = 0;
  engine::RunStatistics statistics;
  bool failed = false;
};

ContactRun runOne(const samples::SceneOptions& base, const std::string& sceneName,
                  bool selfContact, int resolution, int frames) {
  samples::SceneOptions options = base;
  options.resolution = resolution;
  options.frames = frames;
  options.selfContact = selfContact ? 1 : 0;
  options.cloth.threads = 1;
  engine::Scene scene = samples::findBuiltInScene(sceneName)->build(options);
  engine::RunRecorder recorder;
  ContactRun run{sceneName, selfContact, resolution, {}, false};
  for (int frame = 0; frame < frames; ++frame) {
    const engine::FrameRecord record = scene.loop->tick();
    recorder.record(record.components.front().profile, record.components.front().overBudget);
  }
  run.statistics = recorder.statistics();
  const cloth::Cloth& cloth = scene.loop->components().front()->cloth();
  run.failed = run.statistics.failedFrames > 0 || run.statistics.maxPenetrations > 0 ||
               !cloth.state().positions.allFinite();
  return run;
}

}  // namespace

bool runContactBench(const samples::SceneOptions& base, const std::vector<int>& resolutions,
                     int frames, nlohmann::json& runs) {
  std::printf("\ncontact: drape-sphere and fold, %d frames at 30 fps, 1 thread, with and without "
              "self-contact\n",
              frames);
  std::printf("%-13s %4s %5s %9s %9s %8s %7s %7s %8s %8s %8s %9s %s\n", "scene", "res", "self",
              "cpu med", "cpu p95", "collide", "share", "steps/f", "rejected", "contacts",
              "springs", "crossings", "status");
  std::vector<ContactRun> done;
  bool allGood = true;
  for (const char* sceneName : {"drape-sphere", "fold"}) {
    for (int resolution : resolutions) {
      for (bool selfContact : {false, true}) {
        const ContactRun run = runOne(base, sceneName, selfContact, resolution, frames);
        const engine::RunStatistics& s = run.statistics;
        const double share = s.msWallTotal > 0.0 ? s.msCollideTotal / s.msWallTotal : 0.0;
        std::printf("%-13s %4d %5s %9.2f %9.2f %8.2f %6.0f%% %7.2f %8d %8d %8d %9d %s\n",
                    sceneName, resolution, selfContact ? "on" : "off", s.msMedian, s.msP95,
                    s.msCollideMedian, 100.0 * share, s.stepsPerFrame(), s.rejected,
                    s.maxContacts, s.maxSelfContacts, s.crossingRejections,
                    run.failed ? "FAILED" : "ok");
        std::fflush(stdout);
        allGood = allGood && !run.failed;
        runs.push_back({{"scene", sceneName},
                        {"res", resolution},
                        {"self_contact", selfContact},
                        {"frames", s.frames},
                        {"ms_per_frame_cpu_median", s.msMedian},
                        {"ms_per_frame_cpu_p95", s.msP95},
                        {"ms_per_frame_cpu_mean", s.msMean},
                        {"ms_collide_median", s.msCollideMedian},
                        {"collide_share", share},
                        {"steps_per_frame", s.stepsPerFrame()},
                        {"rejected", s.rejected},
                        {"crossing_rejections", s.crossingRejections},
                        {"max_contacts", s.maxContacts},
                        {"max_self_contacts", s.maxSelfContacts},
                        {"max_penetrations", s.maxPenetrations},
                        {"failed_frames", s.failedFrames},
                        {"failed", run.failed}});
        done.push_back(run);
      }
    }
  }
  std::printf("\nself-contact cost (mean CPU ms per frame, on / off; the target is at most 2 at "
              "64x64):\n%-13s %4s %9s %9s %7s\n", "scene", "res", "off", "on", "on/off");
  for (std::size_t k = 0; k + 1 < done.size(); k += 2) {
    const double off = done[k].statistics.msMean, on = done[k + 1].statistics.msMean;
    std::printf("%-13s %4d %9.2f %9.2f %7.2f\n", done[k].scene.c_str(), done[k].resolution, off,
                on, off > 0.0 ? on / off : 0.0);
  }
  std::printf("(cpu med, p95: CPU ms per frame; collide: median ms per frame of contact "
              "detection, the contact terms and the crossing checks; share: its part of the "
              "wall time; contacts, springs: the most particles on obstacles and cloth-cloth "
              "springs at a frame end; crossings: steps halved because a triangle would have "
              "crossed another or an edge an obstacle. fold without self-contact lets the layers "
              "pass through each other: it is the cost of the same motion unchecked.)\n");
  return allGood;
}

}  // namespace largesteps::tools
