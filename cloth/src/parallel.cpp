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

}  // namespace largesteps::cloth
