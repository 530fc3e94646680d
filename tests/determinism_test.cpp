// The same scene stepped twice gives bit-identical states (Box2D's determinism check).

#include <catch2/catch.hpp>
#include <cstring>

#include "scene_test_support.h"

using namespace largesteps;

namespace {

cloth::Vector runHangingSheet(int frames, int resolution = 16, int threads = 1,
                              bool paperSolver = false) {
  samples::SceneOptions options;
  options.resolution = resolution;
  options.cloth.threads = threads;
  if (paperSolver) options.cloth.solver = cloth::PcgSettings::paper();
  engine::Scene scene = samples::buildHangingSheet(options);
  testing::runFrames(scene, frames);
  return testing::firstCloth(scene).state().positions;
}

}  // namespace

TEST_CASE("two runs of the same scene end in bit-identical states", "[determinism]") {
  const cloth::Vector first = runHangingSheet(45);
  const cloth::Vector second = runHangingSheet(45);
  REQUIRE(first.size() == second.size());
  CHECK(std::memcmp(first.data(), second.data(), sizeof(double) * first.size()) == 0);
  // And the run actually moved (a state that never changed would pass trivially).
  const cloth::Vector start = runHangingSheet(0);
  CHECK((first - start).norm() > 0.1);
}

// The thread count changes who computes what, never the result: every parallel loop writes
// disjoint entries and every sum runs in a fixed order (cloth/include/largesteps/cloth/parallel.h).
// 128x128 is large enough to get two threads (one per 8192 particles) and for the element
// loops, the assembly, the matrix products and the multigrid sweeps to take their parallel paths.
TEST_CASE("a scene run on one thread and on two ends in bit-identical states", "[determinism]") {
  const bool paperSolver = GENERATE(false, true);
  CAPTURE(paperSolver);
  const cloth::Vector one = runHangingSheet(3, 128, 1, paperSolver);
  const cloth::Vector two = runHangingSheet(3, 128, 2, paperSolver);
  REQUIRE(one.size() == two.size());
  CHECK(std::memcmp(one.data(), two.data(), sizeof(double) * one.size()) == 0);
  CHECK((one - runHangingSheet(0, 128)).norm() > 0.01);
}
