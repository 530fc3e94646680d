#pragma once
// The progress line of a long run on a terminal: frame k of n, ms per frame and the time left,
// rewritten in place about twice a second. Silent when standard output is not a terminal (a
// log or a pipe gets only the summary).

#include <chrono>

namespace largesteps::tools {

class ProgressLine {
 public:
  ProgressLine(int frames, bool wanted);
  // After frame `frame` (1-based), which took `msFrame` wall-clock ms.
  void update(int frame, double msFrame);
  // Clears the line.
  void finish();

 private:
  int frames_;
  bool active_;
  double msSum_ = 0.0;
  std::chrono::steady_clock::time_point lastPrint_;
};

}  // namespace largesteps::tools
