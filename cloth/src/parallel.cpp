#include "largesteps/cloth/parallel.h"

#include <omp.h>

namespace largesteps::cloth {

int hardwareThreadCount() {
  return std::max(1, omp_get_num_procs());
}

int resolveThreadCount(int requested) {
  const int available = hardwareThreadCount();
  if (requested <= 0)
    return available;
  return std::min(requested, available);
}

int threadsForParticles(int requested, Index particles) {
  return std::max(1, std::min(resolveThreadCount(requested), static_cast<int>(particles / 8192)));
}

}  // namespace largesteps::cloth
