#include "progress_line.h"

#include <unistd.h>

#include <cstdio>

namespace largesteps::tools {

ProgressLine::ProgressLine(int frames, bool wanted)
    : frames_(frames), active_(wanted && ::isatty(STDOUT_FILENO) == 1),
      lastPrint_(std::chrono::steady_clock::now()) {}

void ProgressLine::update(int frame, double msFrame) {
  if (!active_) return;
  msSum_ += msFrame;
  const auto now = std::chrono::steady_clock::now();
  if (frame < frames_ && now - lastPrint_ < std::chrono::milliseconds(500)) return;
  lastPrint_ = now;
  const double msPerFrame = msSum_ / frame;
  const double secondsLeft = msPerFrame * (frames_ - frame) / 1000.0;
  std::printf("\r  frame %d of %d, %.1f ms a frame, %.0f s left   ", frame, frames_, msPerFrame,
              secondsLeft);
  std::fflush(stdout);
}

void ProgressLine::finish() {
  if (!active_) return;
  std::printf("\r%60s\r", "");
  std::fflush(stdout);
}

}  // namespace largesteps::tools
