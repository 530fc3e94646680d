#include "coupling_bench.h"

#include <algorithm>
#include <cstdio>

#include "largesteps/engine/run_statistics.h"
#include "scenes/contact_scenes.h"

namespace largesteps::tools {
namespace {

// The hammock's cloth hangs at 1 m; a body held by it stays within this of that height.
constexpr double kHammockHeight = 1.0;  // m
constexpr double kHeldWithin = 0.5;     // m
constexpr double kSettledSpeed = 0.01;  // m/s, the "settles"

struct CouplingRun {
  engine::RunStatistics statistics;
  double lowest = 1e9, highest = -1e9;  // m, the body's height over the last second
  // m/s, the largest speed of any of its points over the last second: its centre's speed plus
  // its turning rate times its bounding radius (a ball spinning in place is not at rest).
  double fastest = 0.0;
  bool finite = true;
  bool held() const {
    return lowest > kHammockHeight - kHeldWithin && highest < kHammockHeight + kHeldWithin;
  }
  bool settled() const { return fastest < kSettledSpeed; }
  bool failed() const {
    return !finite || statistics.failedFrames > 0 || statistics.maxPenetrations > 0 || !held();
  }
};

CouplingRun runOne(const samples::SceneOptions& base, bool implicit, bool ball, double mass,
                   int frames) {
  samples::SceneOptions options = base;
  options.boxMass = mass;
  options.ball = ball;
  options.cloth.threads = 1;
  engine::Scene scene = samples::buildHammock(options);
  scene.world->obstacles().setImplicitCoupling(implicit);
  const int box = scene.world->findBody("box");
  const int lastSecond =
      std::max(0, frames - static_cast<int>(1.0 / scene.loop->framePeriod() + 0.5));
  btVector3 centre;
  btScalar radius = 0;  // m
  scene.world->body(box).getCollisionShape()->getBoundingSphere(centre, radius);
  engine::RunRecorder recorder;
  CouplingRun run;
  for (int frame = 0; frame < frames; ++frame) {
    const engine::FrameRecord record = scene.loop->tick();
    recorder.record(record.components.front().profile, record.components.front().overBudget);
    if (frame < lastSecond) continue;
    const double height = scene.world->poseOf(box).position.y();
    run.lowest = std::min(run.lowest, height);
    run.highest = std::max(run.highest, height);
    const btRigidBody& body = scene.world->body(box);
    run.fastest = std::max(run.fastest, double(body.getLinearVelocity().length() +
                                               body.getAngularVelocity().length() * radius));
  }
  run.statistics = recorder.statistics();
  run.finite = scene.loop->components().front()->cloth().state().positions.allFinite();
  return run;
}

}  // namespace

bool runCouplingBench(const samples::SceneOptions& base, const std::vector<double>& masses,
                      int frames, nlohmann::json& runs) {
  std::printf("\ncoupling: the hammock (%dx%d) holding a 0.2 x 0.1 x 0.2 m box or a ball of 0.1 m "
              "radius, %d frames, 1 thread; the last second is judged\n",
              base.resolution, base.resolution, frames);
  std::printf("%-8s %-4s %8s %9s %9s %8s %8s %9s %7s %8s %s\n", "coupling", "body", "mass kg",
              "cpu med", "cpu p95", "lowest", "highest", "fastest", "steps/f", "rejected",
              "status");
  bool allGood = true;
  for (bool implicit : {true, false}) {
    int held = 0, settled = 0, count = 0;
    for (bool ball : {false, true}) {
      for (double mass : masses) {
        const CouplingRun run = runOne(base, implicit, ball, mass, frames);
        const engine::RunStatistics& s = run.statistics;
        const char* status = run.failed() ? "FAILED" : run.settled() ? "settled" : "moving";
        const char* scheme = implicit ? "implicit" : "explicit";
        std::printf("%-8s %-4s %8.2f %9.2f %9.2f %8.3f %8.3f %9.4f %7.2f %8d %s\n", scheme,
                    ball ? "ball" : "box", mass, s.msMedian, s.msP95, run.lowest, run.highest,
                    run.fastest, s.stepsPerFrame(), s.rejected, status);
        std::fflush(stdout);
        ++count;
        held += run.failed() ? 0 : 1;
        settled += !run.failed() && run.settled() ? 1 : 0;
        // The explicit rows are the comparison; only the default scheme can fail the bench.
        if (implicit) allGood = allGood && !run.failed();
        runs.push_back({{"coupling", scheme},
                        {"body", ball ? "ball" : "box"},
                        {"mass", mass},
                        {"res", base.resolution},
                        {"frames", s.frames},
                        {"ms_per_frame_cpu_median", s.msMedian},
                        {"ms_per_frame_cpu_p95", s.msP95},
                        {"lowest", run.lowest},
                        {"highest", run.highest},
                        {"fastest", run.fastest},
                        {"steps_per_frame", s.stepsPerFrame()},
                        {"rejected", s.rejected},
                        {"failed_frames", s.failedFrames},
                        {"settled", run.settled()},
                        {"failed", run.failed()}});
      }
    }
    std::printf("%s coupling: %d of %d held, %d settled\n", implicit ? "implicit" : "explicit",
                held, count, settled);
  }
  std::printf("(implicit: the bodies' update with the cloth's response (body_response.h), the default; explicit: the scheme before it, for comparison; lowest, highest: the body's centre height over the last second, m, the cloth "
              "hanging at 1 m; fastest: the largest speed of any of its points then (centre's speed plus turning rate times bounding radius), m/s; settled: under %g m/s; "
              "FAILED: a failed frame, a non-finite state, or the body more than %g m from the "
              "cloth's height)\n",
              kSettledSpeed, kHeldWithin);
  return allGood;
}

}  // namespace largesteps::tools
