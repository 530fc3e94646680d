#pragma once
// Frames to a video with the ffmpeg program, when it is installed. Nothing here links against
// ffmpeg: the program is run as a child process, without a shell.

#include <filesystem>
#include <string>

namespace largesteps::engine::render {

// Whether an executable file named ffmpeg is in one of the folders of PATH.
bool ffmpegAvailable();

struct VideoResult {
  bool encoded = false;  // the video was written
  std::string message;   // what happened, one sentence (ffmpeg's last lines on failure)
};

// Runs ffmpeg on directory/pattern (a printf pattern such as "frame_%04d.png", numbered from 1)
// at `fps` frames per second, writing `output` (overwritten): H.264 (libx264) in yuv420p, or
// MPEG-4 part 2 when this ffmpeg has no libx264; odd widths and heights are cropped by one
// pixel, as yuv420p needs even ones. When ffmpeg is not on PATH it does nothing and says so.
VideoResult encodeVideo(const std::filesystem::path& directory, const std::string& pattern,
                        double fps, const std::filesystem::path& output);

}  // namespace largesteps::engine::render
