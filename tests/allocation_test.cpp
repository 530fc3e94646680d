// A step allocates nothing once its buffers are sized: every buffer belongs to the asset's
// solver and is sized on the first step (the "allocation-free steps"). Counted by
// replacing the global operator new in this test program.

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "scene_test_support.h"

namespace {
std::atomic<long> allocations{0};
std::atomic<bool> trapping{false};
}  // namespace

void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (trapping.load(std::memory_order_relaxed)) __builtin_trap();
  if (void* pointer = std::malloc(size == 0 ? 1 : size)) return pointer;
  throw std::bad_alloc();
}
void operator delete(void* pointer) noexcept { std::free(pointer); }
void operator delete(void* pointer, std::size_t) noexcept { std::free(pointer); }

using namespace largesteps;

TEST_CASE("cloth frames after the first allocate nothing, with either solver and on two threads",
          "[allocation]") {
  const bool paperSolver = GENERATE(false, true);
  const int threads = GENERATE(1, 2);
  CAPTURE(paperSolver, threads);
  samples::SceneOptions options;
  options.resolution = 128;  // large enough for two threads (one per 8192 particles)
  options.cloth.threads = threads;
  if (paperSolver) options.cloth.solver = cloth::PcgSettings::paper();
  engine::Scene scene = samples::buildHangingSheet(options);
  cloth::Cloth& sheet = scene.loop->components().front()->cloth();
  for (int frame = 0; frame < 3; ++frame) sheet.advance(1.0 / 30.0);  // sizes every buffer
  const long before = allocations.load();
  // LARGESTEPS_TRAP_ALLOCATION=1 stops at the first allocation, for a debugger's backtrace.
  trapping = std::getenv("LARGESTEPS_TRAP_ALLOCATION") != nullptr;
  for (int frame = 0; frame < 2; ++frame) sheet.advance(1.0 / 30.0);
  trapping = false;
  const long during = allocations.load() - before;
  CHECK(during == 0);
  // The counter works: an allocation is seen.
  const long beforeProbe = allocations.load();
  auto* probe = new int(7);
  const long probed = allocations.load() - beforeProbe;
  delete probe;
  CHECK(probed == 1);
}
