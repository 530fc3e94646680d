#pragma once
// Files a run writes: stats.csv (one row per frame) and, on request, one OBJ per frame.

#include <filesystem>
#include <fstream>
#include <string>

#include "largesteps/engine/frame_loop.h"

namespace largesteps::engine {

// stats.csv for a scene with one cloth (the first component); the timing columns are the ones
// whose names start with "ms_" (everything else is deterministic). ms_step is CPU ms of the
// stepping thread over the frame, ms_wall the wall-clock ms, the stage columns wall-clock.
class StatsWriter {
 public:
  // Both throw std::runtime_error naming the file when it cannot be written.
  explicit StatsWriter(const std::filesystem::path& path);
  // msRender: wall-clock ms the frame's image took (0 when not rendered).
  void write(const FrameRecord& record, double msRender = 0.0);

 private:
  std::filesystem::path path_;
  std::ofstream file_;
};

// Every cloth of the loop as a Wavefront OBJ, one object (`o NAME`) per cloth component:
// positions at 9 significant digits, rest (u, v) as texture coordinates, triangles with 1-based
// indices over the whole file.
void writeObj(const std::filesystem::path& path, const FrameLoop& loop);

}  // namespace largesteps::engine
