#pragma once
// largesteps bench --kernels: the per-step element kernels alone (evaluateElements and
// assembleSystem, force_model.h) on a deformed grid sheet, one thread, best of several
// repetitions, so that changes to the kernels can be measured apart from the solver.

namespace largesteps::tools {

// Prints ms per call of each kernel at 16x16, 24x24, 32x32 and 64x64 particles, with a
// fingerprint of the assembled b and A (their norms) so that two builds can be seen to agree.
void runKernelBench();

}  // namespace largesteps::tools
