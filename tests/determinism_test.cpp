// The same scene stepped twice gives bit-identical states (Box2D's determinism check).

#include <catch2/catch.hpp>
#include <cstring>

#include "scene_test_support.h"

using namespace largesteps;

namespace {

cloth::Vector runHangingSheet(int frames) {
  samples::SceneOptions options;
  options.resolution = 16;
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
