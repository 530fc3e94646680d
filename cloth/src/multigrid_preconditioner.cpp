#include "largesteps/cloth/multigrid_preconditioner.h"

#include <algorithm>
#include <cmath>

#include "largesteps/cloth/colour_order.h"
#include "largesteps/cloth/parallel.h"
#include "largesteps/cloth/prefilter.h"

namespace largesteps::cloth {

void MultigridPreconditioner::build(std::shared_ptr<const BlockSparsityPattern> pattern,
                                    const MultigridSettings& settings) {
  builtFor_ = pattern;
  settings_ = settings;
  levels_.clear();
  levels_.reserve(std::max(1, settings.maxLevels));
  // Each level has a natural numbering (the caller's on the finest, the order the aggregates
  // were formed in below it), in which neighbours are near each other and greedy matching forms
  // compact aggregates, and a storage numbering, its colour order. Aggregation works in the
  // first; the matrices live in the second.
  BlockSparsityPattern natural = *pattern;
  std::vector<Index> colourStart;
  std::vector<Index> order = colourOrder(natural, colourStart);
  std::vector<Index> position, unusedSlots;
  auto stored = std::make_shared<const BlockSparsityPattern>(
      renumber(natural, order, positionOf_, sourceSlot_));
  ordered_ = order;
  position = positionOf_;
  while (true) {
    Level& level = levels_.emplace_back();
    level.pattern = stored;
    level.colourStart = colourStart;
    level.resize();
    for (Vector* vector : {&level.rightHandSide, &level.solution, &level.residual, &level.change,
                           &level.revisitRightHandSide, &level.correction}) {
      vector->setZero(3 * level.rows());
    }
    if (level.rows() <= settings.coarsestRows ||
        static_cast<int>(levels_.size()) >= settings.maxLevels) {
      break;
    }
    Aggregation aggregation = aggregateByMatching(natural);
    // Stop when matching no longer shrinks the level (a mesh of isolated particles, say).
    if (4 * aggregation.coarseCount > 3 * level.rows())
      break;
    BlockSparsityPattern coarseNatural = coarsePattern(natural, aggregation);
    std::vector<Index> coarseOrder = colourOrder(coarseNatural, colourStart);
    std::vector<Index> coarsePosition;
    auto coarse = std::make_shared<const BlockSparsityPattern>(
        renumber(coarseNatural, coarseOrder, coarsePosition, unusedSlots));
    // The aggregation in storage numbers on both sides.
    std::vector<Index> naturalAggregate = aggregation.aggregateOf;
    for (Index k = 0; k < level.rows(); ++k) {
      aggregation.aggregateOf[k] = naturalAggregate[order[k]];
    }
    renameAggregates(aggregation, coarsePosition);
    // For each coarse slot, the fine slots it sums, in ascending order (a gather, so the
    // Galerkin product runs on any number of threads with one result).
    const Index coarseSlots = coarse->slotCount();
    std::vector<Index> target(stored->slotCount());
    level.fineSlotStart.assign(coarseSlots + 1, 0);
    for (Index i = 0; i < stored->rows; ++i) {
      for (Index slot = stored->rowStart[i]; slot < stored->rowStart[i + 1]; ++slot) {
        target[slot] = coarse->findSlot(aggregation.aggregateOf[i],
                                        aggregation.aggregateOf[stored->columns[slot]]);
        ++level.fineSlotStart[target[slot] + 1];
      }
    }
    for (Index s = 0; s < coarseSlots; ++s)
      level.fineSlotStart[s + 1] += level.fineSlotStart[s];
    level.fineOffsets.resize(stored->slotCount());
    std::vector<Index> next(level.fineSlotStart.begin(), level.fineSlotStart.end() - 1);
    for (Index slot = 0; slot < stored->slotCount(); ++slot) {
      level.fineOffsets[next[target[slot]]++] = level.pairs.offsetOfSlot(slot);
    }
    level.aggregation = std::move(aggregation);
    natural = std::move(coarseNatural);
    order = std::move(coarseOrder);
    position = std::move(coarsePosition);
    stored = coarse;
  }
  // A dense factor only where it is small: when coarsening stopped early (a level cap, or a
  // mesh that does not aggregate) the last level is relaxed instead of solved.
  denseCoarsest_ = levels_.back().rows() <= kDenseCoarsestRows;
  const Index coarsestSize = denseCoarsest_ ? 3 * levels_.back().rows() : 0;
  coarsest_.setZero(coarsestSize, coarsestSize);
}

void MultigridPreconditioner::galerkin(const Level& fine, Level& coarse) {
  const BlockSparsityPattern& pattern = *coarse.pattern;
  const double* fineValues = fine.pairs.values.data();
  double* coarseValues = coarse.pairs.values.data();
  parallelFor(threads_, pattern.rows, [&](Index begin, Index end) {
    for (Index slot = pattern.rowStart[begin]; slot < pattern.rowStart[end]; ++slot) {
      // Entries two doubles apart (row_pairs.h).
      double sum[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      for (Index k = fine.fineSlotStart[slot]; k < fine.fineSlotStart[slot + 1]; ++k) {
        const double* block = fineValues + fine.fineOffsets[k];
        for (int entry = 0; entry < 9; ++entry)
          sum[entry] += block[2 * entry];
      }
      double* out = coarseValues + coarse.pairs.offsetOfSlot(slot);
      for (int entry = 0; entry < 9; ++entry)
        out[2 * entry] = sum[entry];
    }
  });
  // Extra blocks that land in the coarse pattern join its blocks; the others stay extra.
  coarse.extraBlocks.clear();
  for (const BlockSparseMatrix::ExtraBlock& extra : fine.extraBlocks) {
    const Index row = fine.aggregation.aggregateOf[extra.row];
    const Index column = fine.aggregation.aggregateOf[extra.column];
    const Index slot = pattern.findSlot(row, column);
    if (slot >= 0) {
      coarse.pairs.block(slot) += extra.value;
    } else {
      coarse.extraBlocks.push_back({row, column, extra.value});
    }
  }
  mergeExtraBlocks(coarse.extraBlocks);
}

bool MultigridPreconditioner::update(const BlockSparseMatrix& matrix, const ParticleFilter& filter,
                                     int threads) {
  threads_ = std::max(1, threads);
  // The finest level: A in colour order, then prefiltered.
  Level& finest = levels_.front();
  finest.pairs.fill(matrix.values(), sourceSlot_.data(), threads_);
  finest.extraBlocks.clear();
  for (const BlockSparseMatrix::ExtraBlock& extra : matrix.extraBlocks()) {
    finest.extraBlocks.push_back({positionOf_[extra.row], positionOf_[extra.column], extra.value});
  }
  mergeExtraBlocks(finest.extraBlocks);
  prefilterInPlace(*finest.pattern, finest.pairs, finest.extraBlocks, filter, &positionOf_);
  for (std::size_t l = 1; l < levels_.size(); ++l)
    galerkin(levels_[l - 1], levels_[l]);

  bool invertible = true;
  for (Level& level : levels_) {
    if (!level.update(threads_, partials_))
      invertible = false;
  }
  if (!denseCoarsest_)
    return invertible;
  // The coarsest level, dense: a few dozen rows, so its Cholesky factor costs microseconds.
  const Level& last = levels_.back();
  const BlockSparsityPattern& lastPattern = *last.pattern;
  coarsest_.setZero();
  for (Index i = 0; i < lastPattern.rows; ++i) {
    for (Index slot = lastPattern.rowStart[i]; slot < lastPattern.rowStart[i + 1]; ++slot) {
      coarsest_.block<3, 3>(3 * i, 3 * lastPattern.columns[slot]) += last.pairs.block(slot);
    }
  }
  for (const BlockSparseMatrix::ExtraBlock& extra : last.extraBlocks) {
    coarsest_.block<3, 3>(3 * extra.row, 3 * extra.column) += extra.value;
  }
  coarsestFactor_.compute(coarsest_);
  return invertible && coarsestFactor_.info() == Eigen::Success;
}

void MultigridPreconditioner::restrictResidual(const Level& fine, Vector& coarseRightHandSide) {
  // Each aggregate sums its members' residuals, computed beforehand in storage order (a
  // front-to-back pass over the matrix). Summing the members' rows on the spot instead reads the
  // matrix out of order, because an aggregate's members have different colours: measured 2x
  // slower.
  const double* residual = fine.residual.data();
  double* coarse = coarseRightHandSide.data();
  const Aggregation& aggregation = fine.aggregation;
  parallelFor(
      threads_, aggregation.coarseCount,
      [&](Index begin, Index end) {
        for (Index aggregate = begin; aggregate < end; ++aggregate) {
          double sum[3] = {0.0, 0.0, 0.0};
          for (Index m = aggregation.memberStart[aggregate];
               m < aggregation.memberStart[aggregate + 1]; ++m) {
            const double* r = residual + 3 * aggregation.members[m];
            sum[0] += r[0];
            sum[1] += r[1];
            sum[2] += r[2];
          }
          coarse[3 * aggregate] = sum[0];
          coarse[3 * aggregate + 1] = sum[1];
          coarse[3 * aggregate + 2] = sum[2];
        }
      },
      kVectorParallelThreshold / 3);
}

int MultigridPreconditioner::visitsOf(std::size_t l) const {
  return l == 1 || levels_[l].rows() >= settings_.revisitRows ? settings_.coarseVisits : 1;
}

void MultigridPreconditioner::cycle(std::size_t l, const Vector& rightHandSide, Vector& solution) {
  Level& level = levels_[l];
  if (l + 1 == levels_.size()) {
    if (denseCoarsest_) {
      solution = rightHandSide;
      coarsestFactor_.solveInPlace(solution);
    } else {
      // A symmetric pair of sweeps keeps the cycle symmetric positive definite.
      forwardSweepFromZero(level, rightHandSide, solution, threads_);
      sweep(level, rightHandSide, solution, level.change, false, threads_);
    }
    return;
  }
  Level& coarse = levels_[l + 1];
  // Pre-smoothing; the residual it leaves costs half a product (gauss_seidel.h).
  const int sweeps = std::max(1, settings_.smoothingSweeps);
  forwardSweepFromZero(level, rightHandSide, solution, threads_);
  const Vector* change = &solution;
  for (int s = 1; s < sweeps; ++s) {
    sweep(level, rightHandSide, solution, level.change, true, threads_);
    change = &level.change;
  }
  residualAfterForwardSweep(level, *change, level.residual, threads_);
  restrictResidual(level, coarse.rightHandSide);
  cycle(l + 1, coarse.rightHandSide, coarse.solution);
  if (l + 2 < levels_.size()) {
    for (int visit = 1; visit < visitsOf(l + 1); ++visit) {
      // The coarse level's last operation was its backward sweep, so its residual (of the sum
      // of all visits so far) is half a product away.
      Vector& revisit = coarse.revisitRightHandSide;
      residualAfterBackwardSweep(coarse, coarse.change, revisit, threads_);
      cycle(l + 1, revisit, coarse.correction);
      coarse.solution += coarse.correction;
    }
  }
  const double scale = std::clamp(settings_.coarseCorrectionScale, 0.0, 1.9);
  const double* correction = coarse.solution.data();
  const Index* aggregateOf = level.aggregation.aggregateOf.data();
  double* x = solution.data();
  parallelFor(
      threads_, level.rows(),
      [&](Index begin, Index end) {
        for (Index i = begin; i < end; ++i) {
          const double* e = correction + 3 * aggregateOf[i];
          x[3 * i] += scale * e[0];
          x[3 * i + 1] += scale * e[1];
          x[3 * i + 2] += scale * e[2];
        }
      },
      kVectorParallelThreshold / 3);
  for (int s = 0; s < sweeps; ++s) {
    sweep(level, rightHandSide, solution, level.change, false, threads_);
  }
}

void MultigridPreconditioner::apply(const Vector& in, Vector& out) {
  Level& finest = levels_.front();
  const Index rows = finest.rows();
  parallelFor(
      threads_, rows,
      [&](Index begin, Index end) {
        for (Index k = begin; k < end; ++k)
          particle(finest.rightHandSide, k) = particle(in, ordered_[k]);
      },
      kVectorParallelThreshold / 3);
  cycle(0, finest.rightHandSide, finest.solution);
  parallelFor(
      threads_, rows,
      [&](Index begin, Index end) {
        for (Index k = begin; k < end; ++k)
          particle(out, ordered_[k]) = particle(finest.solution, k);
      },
      kVectorParallelThreshold / 3);
}

void MultigridPreconditioner::applyInOrder(const Vector& in, Vector& out, Vector* residual) {
  cycle(0, in, out);
  if (residual == nullptr)
    return;
  Level& finest = levels_.front();
  if (levels_.size() == 1 && denseCoarsest_) {
    multiply(finest, out, *residual, threads_);
    *residual = in - *residual;
  } else {
    residualAfterBackwardSweep(finest, finest.change, *residual, threads_);
  }
}

void MultigridPreconditioner::multiplyFinest(const Vector& in, Vector& out) const {
  multiply(levels_.front(), in, out, threads_);
}

double MultigridPreconditioner::bytesPerApplication() const {
  // Per level and visit, in matrix passes (each block: 72 bytes and its 4-byte column index,
  // plus the row starts): the forward sweep from zero and the residual after it read half the
  // blocks each, every further sweep all of them, so s sweeps each way make 2 s passes; a
  // revisit's residual is half a pass. The coarsest level reads its dense factor twice (forward
  // and back substitution), or is relaxed by a forward sweep from zero and a backward one.
  const int sweeps = std::max(1, settings_.smoothingSweeps);
  double bytes = 0.0;
  double visits = 1.0;  // of level l per application
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    const BlockSparsityPattern& pattern = *levels_[l].pattern;
    const double matrixBytes = 76.0 * pattern.slotCount() + 4.0 * pattern.rows;
    if (l > 0)
      visits *= l + 1 < levels_.size() ? visitsOf(l) : 1;  // the coarsest: once per visit above
    if (l + 1 == levels_.size()) {
      const double n = static_cast<double>(coarsest_.rows());
      bytes += denseCoarsest_ ? visits * 8.0 * n * n : visits * 1.5 * matrixBytes;
      break;
    }
    bytes += visits * 2.0 * sweeps * matrixBytes;
    if (l > 0)
      bytes += 0.5 * (visits - visits / visitsOf(l)) * matrixBytes;
  }
  return bytes;
}

}  // namespace largesteps::cloth
