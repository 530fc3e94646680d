#pragma once
// Adds the milliseconds a scope took to a profile field: wall-clock (StageTimer) or CPU time of
// the calling thread (CpuTimer, what a frame's CPU budget is measured in).

#include <chrono>
#include <ctime>

namespace largesteps::cloth {

// CPU time of the calling thread, ms since an arbitrary origin.
inline double threadCpuMilliseconds() {
  timespec time{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &time);
  return 1e3 * double(time.tv_sec) + 1e-6 * double(time.tv_nsec);
}

class StageTimer {
 public:
  explicit StageTimer(double& milliseconds)
      : milliseconds_(milliseconds), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    milliseconds_ +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
            .count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& milliseconds_;
  std::chrono::steady_clock::time_point start_;
};

class CpuTimer {
 public:
  explicit CpuTimer(double& milliseconds)
      : milliseconds_(milliseconds), start_(threadCpuMilliseconds()) {}
  ~CpuTimer() { milliseconds_ += threadCpuMilliseconds() - start_; }
  CpuTimer(const CpuTimer&) = delete;
  CpuTimer& operator=(const CpuTimer&) = delete;

 private:
  double& milliseconds_;
  double start_;
};

}  // namespace largesteps::cloth
