#pragma once
// The frame-time chart of `largesteps profile`: per frame, the wall-clock ms of each stage
// stacked, with the CPU ms of the frame as a line and its median and 95th percentile marked, as
// a PNG drawn by gnuplot (gnuplot-nox, which tools/setup installs).

#include <filesystem>
#include <string>
#include <vector>

#include "largesteps/cloth/step_profile.h"

namespace largesteps::tools {

struct ChartResult {
  bool written = false;
  std::string message;  // the chart's path, or why there is none
};

// Writes DIRECTORY/frame_times.dat and frame_times.gp and runs gnuplot on them to make
// DIRECTORY/frame_times.png. Without gnuplot the data and script stay, and the message says so.
ChartResult writeFrameTimeChart(const std::vector<cloth::FrameProfile>& frames,
                                const std::filesystem::path& directory, const std::string& title);

// The full path of an executable found on PATH, or an empty path.
std::filesystem::path findExecutable(const std::string& name);

}  // namespace largesteps::tools
