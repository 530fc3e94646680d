#include "largesteps/cloth/gauss_seidel.h"

#include <memory>
#include <type_traits>

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

namespace {

// The pairs' blocks and inverses are 18 doubles (144 bytes) each in std::vectors, so they sit on
// 16-byte boundaries when the allocator gives that: the kernels tell the compiler, which then
// reads them as operands of the vector instructions instead of loading them separately.
static_assert(__STDCPP_DEFAULT_NEW_ALIGNMENT__ >= 16);

// The running sums of a pair of rows (row_pairs.h): component c of row l at sum[c][l].
using PairSums = double[3][2];

// sums -= sum of A_k x_column(k) over the paired slots [first, last), both rows at once: the
// lane loops are what the compiler turns into two-wide vector operations, one per entry. The
// sums are copied into locals so that they stay in registers across the loop.
inline void subtractPairProducts(const RowPairBlocks& pairs, const double* x, Index first,
                                 Index last, PairSums sums) {
  const Index* offsets = pairs.offsets.data();
  const double* values = pairs.values.data();
  double r0[2] = {sums[0][0], sums[0][1]}, r1[2] = {sums[1][0], sums[1][1]},
         r2[2] = {sums[2][0], sums[2][1]};
  for (Index k = first; k < last; ++k) {
    const double* a = std::assume_aligned<16>(values + 18 * k);
    const double* xa = x + offsets[2 * k];
    const double* xb = x + offsets[2 * k + 1];
    const double x0[2] = {xa[0], xb[0]}, x1[2] = {xa[1], xb[1]}, x2[2] = {xa[2], xb[2]};
    double t0[2], t1[2], t2[2];
#pragma omp simd
    for (int lane = 0; lane < 2; ++lane) {
      t0[lane] = a[lane] * x0[lane] + a[2 + lane] * x1[lane] + a[4 + lane] * x2[lane];
      t1[lane] = a[6 + lane] * x0[lane] + a[8 + lane] * x1[lane] + a[10 + lane] * x2[lane];
      t2[lane] = a[12 + lane] * x0[lane] + a[14 + lane] * x1[lane] + a[16 + lane] * x2[lane];
    }
#pragma omp simd
    for (int lane = 0; lane < 2; ++lane) {
      r0[lane] -= t0[lane];
      r1[lane] -= t1[lane];
      r2[lane] -= t2[lane];
    }
  }
  for (int lane = 0; lane < 2; ++lane) {
    sums[0][lane] = r0[lane];
    sums[1][lane] = r1[lane];
    sums[2][lane] = r2[lane];
  }
}

// sums = the pair's rows of v: both (`full`) or the first, the second's sums zero. A pair of
// one row ends a colour of odd size; the others take the straight path, without a test per
// entry, which keeps the sums in registers.
template <bool full>
inline void loadPair(const RowPairBlocks::Pair& pair, const double* v, PairSums sums) {
  const double* first = v + 3 * pair.row;
  for (int c = 0; c < 3; ++c) {
    sums[c][0] = first[c];
    sums[c][1] = full ? first[3 + c] : 0.0;
  }
}

// The pair's rows of v = sums (the second row's only when `full`).
template <bool full>
inline void storePair(const RowPairBlocks::Pair& pair, const PairSums sums, double* v) {
  double* first = v + 3 * pair.row;
  for (int c = 0; c < 3; ++c) {
    first[c] = sums[c][0];
    if (full)
      first[3 + c] = sums[c][1];
  }
}

// out = D r for the pair's two 3x3 blocks D, stored interleaved like the pairs' blocks.
inline void multiplyPairBlocks(const double* blocks, const PairSums r, PairSums out) {
  const double* d = std::assume_aligned<16>(blocks);
#pragma omp simd
  for (int lane = 0; lane < 2; ++lane) {
    for (int c = 0; c < 3; ++c) {
      out[c][lane] = d[6 * c + lane] * r[0][lane] + d[6 * c + 2 + lane] * r[1][lane] +
                     d[6 * c + 4 + lane] * r[2][lane];
    }
  }
}

// Calls body(p, full) for the pairs p of each colour in turn (forward or in reverse), the
// pairs of one colour on up to `threads` threads (a pair is two rows: the threshold stays 128
// rows); `full` is std::true_type for a pair of two rows, std::false_type for one.
template <class Body>
void forEachPairByColour(const GaussSeidelLevel& level, bool forward, int threads, Body&& body) {
  const RowPairBlocks& pairs = level.pairs;
  const Index colours = static_cast<Index>(pairs.colourPairStart.size()) - 1;
  for (Index step = 0; step < colours; ++step) {
    const Index colour = forward ? step : colours - 1 - step;
    const Index first = pairs.colourPairStart[colour];
    const Index count = pairs.colourPairStart[colour + 1] - first;
    parallelFor(
        threads, count,
        [&](Index begin, Index end) {
          for (Index p = first + begin; p < first + end; ++p) {
            if (pairs.pairs[p].rows == 2) {
              body(p, std::true_type{});
            } else {
              body(p, std::false_type{});
            }
          }
        },
        kParallelThreshold / 2);
  }
}

// residual = shift change - (the part `upper` or lower of A without its diagonal) change
// - E change.
void residualAfterSweep(const GaussSeidelLevel& level, const Vector& change, Vector& residual,
                        bool upper, int threads) {
  const RowPairBlocks& pairs = level.pairs;
  // Without extra blocks the shift is zero, and so is its term.
  const bool extras = !level.extraBlocks.empty();
  const double* shift = level.shift.data();
  const double* delta = change.data();
  double* out = residual.data();
  auto residualOfPair = [&](const RowPairBlocks::Pair& pair, auto full) {
    PairSums r = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
    if (extras) {
      loadPair<full>(pair, delta, r);
      const double s[2] = {shift[pair.row], full ? shift[pair.row + 1] : 0.0};
      for (int c = 0; c < 3; ++c) {
        r[c][0] *= s[0];
        r[c][1] *= s[1];
      }
    }
    if (upper) {
      subtractPairProducts(pairs, delta, pair.diagonal + 1, pair.end, r);
    } else {
      subtractPairProducts(pairs, delta, pair.begin, pair.diagonal, r);
    }
    storePair<full>(pair, r, out);
  };
  parallelFor(
      threads, static_cast<Index>(pairs.pairs.size()),
      [&](Index begin, Index end) {
        for (Index p = begin; p < end; ++p) {
          if (pairs.pairs[p].rows == 2) {
            residualOfPair(pairs.pairs[p], std::true_type{});
          } else {
            residualOfPair(pairs.pairs[p], std::false_type{});
          }
        }
      },
      kParallelThreshold / 2);
  for (const BlockSparseMatrix::ExtraBlock& extra : level.extraBlocks) {
    residual.segment<3>(3 * extra.row) -= extra.value * change.segment<3>(3 * extra.column);
  }
}

}  // namespace

void GaussSeidelLevel::resize() {
  pairs.build(*pattern, colourStart);
  shift.assign(rows(), 0.0);
  inverse.assign(18 * pairs.pairs.size(), 0.0);
  extraProduct.setZero(3 * rows());
}

bool GaussSeidelLevel::update(int threads, std::vector<double>& partials) {
  std::fill(shift.begin(), shift.end(), 0.0);
  for (const BlockSparseMatrix::ExtraBlock& extra : extraBlocks) {
    shift[extra.row] += extra.value.norm();
  }
  const Index pairCount = static_cast<Index>(pairs.pairs.size());
  const double singular = parallelSum(
      threads, pairCount, partials,
      [&](Index begin, Index end) {
        double count = 0.0;
        for (Index p = begin; p < end; ++p) {
          const RowPairBlocks::Pair& pair = pairs.pairs[p];
          for (Index lane = 0; lane < pair.rows; ++lane) {
            const Index i = pair.row + lane;
            Matrix3 diagonal = pairs.block(pattern->diagonalSlot[i]);
            diagonal.diagonal().array() += shift[i];
            const Matrix3 blockInverse = diagonal.inverse();
            if (!blockInverse.allFinite())
              count += 1.0;
            for (int c = 0; c < 3; ++c) {
              for (int k = 0; k < 3; ++k)
                inverse[18 * p + 6 * c + 2 * k + lane] = blockInverse(c, k);
            }
          }
        }
        return count;
      },
      kParallelThreshold / 2);
  return singular == 0.0;
}

void multiply(const GaussSeidelLevel& level, const Vector& x, Vector& out, int threads) {
  const RowPairBlocks& pairs = level.pairs;
  const double* in = x.data();
  double* result = out.data();
  auto productOfPair = [&](const RowPairBlocks::Pair& pair, auto full) {
    PairSums sums = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
    subtractPairProducts(pairs, in, pair.begin, pair.end, sums);
    for (int c = 0; c < 3; ++c) {
      sums[c][0] = -sums[c][0];
      sums[c][1] = -sums[c][1];
    }
    storePair<full>(pair, sums, result);
  };
  parallelFor(
      threads, static_cast<Index>(pairs.pairs.size()),
      [&](Index begin, Index end) {
        for (Index p = begin; p < end; ++p) {
          if (pairs.pairs[p].rows == 2) {
            productOfPair(pairs.pairs[p], std::true_type{});
          } else {
            productOfPair(pairs.pairs[p], std::false_type{});
          }
        }
      },
      kParallelThreshold / 2);
  for (const BlockSparseMatrix::ExtraBlock& extra : level.extraBlocks) {
    out.segment<3>(3 * extra.row) += extra.value * x.segment<3>(3 * extra.column);
  }
}

void forwardSweepFromZero(const GaussSeidelLevel& level, const Vector& rightHandSide,
                          Vector& solution, int threads) {
  const double* inverse = level.inverse.data();
  const double* b = rightHandSide.data();
  double* x = solution.data();
  forEachPairByColour(level, true, threads, [&](Index p, auto full) {
    const RowPairBlocks::Pair& pair = level.pairs.pairs[p];
    // Only earlier colours, left of the diagonal, have been written; the rest of x is zero
    // (or stale, and never read).
    PairSums r, solved;
    loadPair<full>(pair, b, r);
    subtractPairProducts(level.pairs, x, pair.begin, pair.diagonal, r);
    multiplyPairBlocks(inverse + 18 * p, r, solved);
    storePair<full>(pair, solved, x);
  });
}

void sweep(GaussSeidelLevel& level, const Vector& rightHandSide, Vector& solution, Vector& change,
           bool forward, int threads) {
  const bool extras = !level.extraBlocks.empty();
  if (extras) {
    level.extraProduct.setZero();
    for (const BlockSparseMatrix::ExtraBlock& extra : level.extraBlocks) {
      level.extraProduct.segment<3>(3 * extra.row) +=
          extra.value * solution.segment<3>(3 * extra.column);
    }
  }
  const double* inverse = level.inverse.data();
  const double* b = rightHandSide.data();
  const double* t = level.extraProduct.data();
  double* x = solution.data();
  double* delta = change.data();
  forEachPairByColour(level, forward, threads, [&](Index p, auto full) {
    const RowPairBlocks::Pair& pair = level.pairs.pairs[p];
    // In place, so the rows of the colours already relaxed enter with their new values.
    PairSums r, step, updated;
    loadPair<full>(pair, b, r);
    if (extras) {
      PairSums extra;
      loadPair<full>(pair, t, extra);
      for (int c = 0; c < 3; ++c) {
        r[c][0] -= extra[c][0];
        r[c][1] -= extra[c][1];
      }
    }
    subtractPairProducts(level.pairs, x, pair.begin, pair.end, r);
    multiplyPairBlocks(inverse + 18 * p, r, step);
    loadPair<full>(pair, x, updated);
    for (int c = 0; c < 3; ++c) {
      updated[c][0] += step[c][0];
      updated[c][1] += step[c][1];
    }
    storePair<full>(pair, step, delta);
    storePair<full>(pair, updated, x);
  });
}

void residualAfterForwardSweep(const GaussSeidelLevel& level, const Vector& change,
                               Vector& residual, int threads) {
  residualAfterSweep(level, change, residual, true, threads);
}

void residualAfterBackwardSweep(const GaussSeidelLevel& level, const Vector& change,
                                Vector& residual, int threads) {
  residualAfterSweep(level, change, residual, false, threads);
}

}  // namespace largesteps::cloth
