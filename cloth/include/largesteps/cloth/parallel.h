#pragma once
// Loops over rows or elements spread across threads, with results that do not depend on the
// thread count: every output entry is written by exactly one iteration, and every sum is taken
// over fixed chunks (whose size depends only on the loop length) and then added up in chunk
// order. So a run with 1 thread and a run with 2 give the same bits (tests/determinism_test.cpp,
// multigrid_test.cpp, prefiltered_pcg_test.cpp).
//
// Small loops run on the calling thread: starting a parallel region costs a few microseconds,
// more than a coarse multigrid level's whole sweep.

#include <algorithm>
#include <vector>

#include "largesteps/cloth/types.h"

namespace largesteps::cloth {

// Threads the machine offers (OpenMP's default), at least 1.
int hardwareThreadCount();
// `requested` if positive, else hardwareThreadCount(); never more than the machine has.
int resolveThreadCount(int requested);

// Threads worth using on a cloth of `particles`: at most `requested` (resolved as above) and
// one per 8192 particles. Measured over eight bench runs: a 64x64 sheet (4096 particles) ran
// 0.87-1.29x as fast on two threads as on one (1.05x on average), a 32x32 one 0.8-1.0x, and a
// 128x128 one 1.29-1.60x.
int threadsForParticles(int requested, Index particles);

// Iterations per chunk, and the smallest loops worth a parallel region: a region costs a few
// microseconds, about 100 matrix rows (each some 100 multiply-adds) or 10,000 vector entries.
inline constexpr Index kChunkSize = 256;
inline constexpr Index kParallelThreshold = 128;    // matrix rows, elements
inline constexpr Index kVectorParallelThreshold = 32768;  // entries of a vector loop

inline Index chunkCount(Index count) {
  return (count + kChunkSize - 1) / kChunkSize;
}

// Calls body(begin, end) over [0, count) in chunks, on up to `threads` threads.
template <class Body>
void parallelFor(int threads, Index count, Body&& body, Index threshold = kParallelThreshold) {
  const Index chunks = chunkCount(count);
  if (threads <= 1 || count < threshold) {
    for (Index chunk = 0; chunk < chunks; ++chunk) {
      body(chunk * kChunkSize, std::min(count, (chunk + 1) * kChunkSize));
    }
    return;
  }
#pragma omp parallel for num_threads(threads) schedule(static)
  for (Index chunk = 0; chunk < chunks; ++chunk) {
    body(chunk * kChunkSize, std::min(count, (chunk + 1) * kChunkSize));
  }
}

// Calls body(begin, end) once per thread on contiguous, nearly equal parts of [0, count). For
// loops whose result must not depend on where the parts are cut: the assembly, where each
// thread adds the elements touching its own rows in ascending element order, so every sum is
// taken in element order whatever the thread count.
template <class Body>
void parallelRanges(int threads, Index count, Body&& body) {
  if (threads <= 1 || count < kParallelThreshold) {
    body(Index{0}, count);
    return;
  }
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int part = 0; part < threads; ++part) {
    const auto begin = static_cast<Index>(static_cast<long long>(count) * part / threads);
    const auto end = static_cast<Index>(static_cast<long long>(count) * (part + 1) / threads);
    body(begin, end);
  }
}

// Sums body(begin, end) -> double over the chunks of [0, count), in chunk order. `partials`
// is scratch, resized only when a longer loop comes.
template <class Body>
double parallelSum(int threads, Index count, std::vector<double>& partials, Body&& body,
                   Index threshold = kParallelThreshold) {
  const Index chunks = chunkCount(count);
  if (static_cast<Index>(partials.size()) < chunks)
    partials.resize(chunks);
  double* partial = partials.data();
  parallelFor(
      threads, count,
      [&](Index begin, Index end) { partial[begin / kChunkSize] = body(begin, end); }, threshold);
  double sum = 0.0;
  for (Index chunk = 0; chunk < chunks; ++chunk)
    sum += partial[chunk];
  return sum;
}

}  // namespace largesteps::cloth
