#include "largesteps/cloth/gauss_seidel.h"

#include "largesteps/cloth/parallel.h"

namespace largesteps::cloth {

namespace {

// r -= sum of A_slot x_column(slot) over the slots [first, last) of one row.
inline void subtractProducts(const Index* columns, const double* values, const double* x,
                             Index first, Index last, double r[3]) {
  double r0 = r[0], r1 = r[1], r2 = r[2];
  for (Index slot = first; slot < last; ++slot) {
    const double* block = values + 9 * slot;
    const double* xj = x + 3 * columns[slot];
    r0 -= block[0] * xj[0] + block[1] * xj[1] + block[2] * xj[2];
    r1 -= block[3] * xj[0] + block[4] * xj[1] + block[5] * xj[2];
    r2 -= block[6] * xj[0] + block[7] * xj[1] + block[8] * xj[2];
  }
  r[0] = r0;
  r[1] = r1;
  r[2] = r2;
}

// out = d r for a row-major 3x3 block d.
inline void multiplyBlock(const double* d, const double r[3], double* out) {
  out[0] = d[0] * r[0] + d[1] * r[1] + d[2] * r[2];
  out[1] = d[3] * r[0] + d[4] * r[1] + d[5] * r[2];
  out[2] = d[6] * r[0] + d[7] * r[1] + d[8] * r[2];
}

// Calls body(begin, end) over the rows of each colour in turn (forward or in reverse), the rows
// of one colour on up to `threads` threads.
template <class Body>
void forEachColour(const GaussSeidelLevel& level, bool forward, int threads, Body&& body) {
  const Index colours = static_cast<Index>(level.colourStart.size()) - 1;
  for (Index step = 0; step < colours; ++step) {
    const Index colour = forward ? step : colours - 1 - step;
    const Index first = level.colourStart[colour];
    const Index count = level.colourStart[colour + 1] - first;
    parallelFor(threads, count, [&](Index begin, Index end) { body(first + begin, first + end); });
  }
}

// residual = shift change - (the part `upper` or lower of A without its diagonal) change
// - E change.
void residualAfterSweep(const GaussSeidelLevel& level, const Vector& change, Vector& residual,
                        bool upper, int threads) {
  const BlockSparsityPattern& pattern = level.matrix.pattern();
  const Index* rowStart = pattern.rowStart.data();
  const Index* diagonalSlot = pattern.diagonalSlot.data();
  const Index* columns = pattern.columns.data();
  const double* values = level.matrix.values();
  const double* shift = level.shift.data();
  const double* delta = change.data();
  double* out = residual.data();
  parallelFor(threads, level.rows(), [&](Index begin, Index end) {
    for (Index i = begin; i < end; ++i) {
      double r[3] = {shift[i] * delta[3 * i], shift[i] * delta[3 * i + 1],
                     shift[i] * delta[3 * i + 2]};
      if (upper) {
        subtractProducts(columns, values, delta, diagonalSlot[i] + 1, rowStart[i + 1], r);
      } else {
        subtractProducts(columns, values, delta, rowStart[i], diagonalSlot[i], r);
      }
      out[3 * i] = r[0];
      out[3 * i + 1] = r[1];
      out[3 * i + 2] = r[2];
    }
  });
  for (const BlockSparseMatrix::ExtraBlock& extra : level.matrix.extraBlocks()) {
    residual.segment<3>(3 * extra.row) -= extra.value * change.segment<3>(3 * extra.column);
  }
}

}  // namespace

void GaussSeidelLevel::resize() {
  shift.assign(rows(), 0.0);
  inverse.assign(9 * static_cast<std::size_t>(rows()), 0.0);
  extraProduct.setZero(3 * rows());
}

bool GaussSeidelLevel::updateInverse(int threads, std::vector<double>& partials) {
  std::fill(shift.begin(), shift.end(), 0.0);
  for (const BlockSparseMatrix::ExtraBlock& extra : matrix.extraBlocks()) {
    shift[extra.row] += extra.value.norm();
  }
  const double singular = parallelSum(threads, rows(), partials, [&](Index begin, Index end) {
    double count = 0.0;
    for (Index i = begin; i < end; ++i) {
      Matrix3 diagonal = matrix.diagonalBlock(i);
      diagonal.diagonal().array() += shift[i];
      const Matrix3 blockInverse = diagonal.inverse();
      if (!blockInverse.allFinite())
        count += 1.0;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(inverse.data() + 9 * i) =
          blockInverse;
    }
    return count;
  });
  return singular == 0.0;
}

void forwardSweepFromZero(const GaussSeidelLevel& level, const Vector& rightHandSide,
                          Vector& solution, int threads) {
  const BlockSparsityPattern& pattern = level.matrix.pattern();
  const Index* rowStart = pattern.rowStart.data();
  const Index* diagonalSlot = pattern.diagonalSlot.data();
  const Index* columns = pattern.columns.data();
  const double* values = level.matrix.values();
  const double* inverse = level.inverse.data();
  const double* b = rightHandSide.data();
  double* x = solution.data();
  forEachColour(level, true, threads, [&](Index begin, Index end) {
    for (Index i = begin; i < end; ++i) {
      // Only earlier colours, left of the diagonal, have been written; the rest of x is
      // zero (or stale, and never read).
      double r[3] = {b[3 * i], b[3 * i + 1], b[3 * i + 2]};
      subtractProducts(columns, values, x, rowStart[i], diagonalSlot[i], r);
      multiplyBlock(inverse + 9 * i, r, x + 3 * i);
    }
  });
}

void sweep(GaussSeidelLevel& level, const Vector& rightHandSide, Vector& solution, Vector& change,
           bool forward, int threads) {
  const BlockSparseMatrix& a = level.matrix;
  const bool extras = !a.extraBlocks().empty();
  if (extras) {
    level.extraProduct.setZero();
    for (const BlockSparseMatrix::ExtraBlock& extra : a.extraBlocks()) {
      level.extraProduct.segment<3>(3 * extra.row) +=
          extra.value * solution.segment<3>(3 * extra.column);
    }
  }
  const BlockSparsityPattern& pattern = a.pattern();
  const Index* rowStart = pattern.rowStart.data();
  const Index* columns = pattern.columns.data();
  const double* values = a.values();
  const double* inverse = level.inverse.data();
  const double* b = rightHandSide.data();
  const double* t = level.extraProduct.data();
  double* x = solution.data();
  double* delta = change.data();
  forEachColour(level, forward, threads, [&](Index begin, Index end) {
    for (Index i = begin; i < end; ++i) {
      // In place, so the rows of the colours already relaxed enter with their new values.
      double r[3] = {b[3 * i], b[3 * i + 1], b[3 * i + 2]};
      if (extras) {
        r[0] -= t[3 * i];
        r[1] -= t[3 * i + 1];
        r[2] -= t[3 * i + 2];
      }
      subtractProducts(columns, values, x, rowStart[i], rowStart[i + 1], r);
      multiplyBlock(inverse + 9 * i, r, delta + 3 * i);
      x[3 * i] += delta[3 * i];
      x[3 * i + 1] += delta[3 * i + 1];
      x[3 * i + 2] += delta[3 * i + 2];
    }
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
