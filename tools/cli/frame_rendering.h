#pragma once
// The images of `largesteps run`: every frame rendered headless (OSMesa) to
// DIR/frame_NNNN.png, then a contact sheet of every k-th frame and, when ffmpeg is installed,
// DIR/<scene>.mp4.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "largesteps/engine/render/osmesa_renderer.h"
#include "largesteps/engine/render/render_scene.h"
#include "scene_loading.h"

namespace largesteps::tools {

class FrameRenderer {
 public:
  // Removes the frame_*.png of an earlier run in `directory` (they would be taken for this
  // run's). Throws std::runtime_error when OSMesa gives no context.
  FrameRenderer(const LoadedScene& loaded, int width, int height,
                std::filesystem::path directory);
  // Renders the scene as it is now into frame_NNNN.png; returns the wall-clock ms it took,
  // writing the file included.
  double render(int frame);
  // The contact sheet and the video; prints a line for each to `report` (null: silent).
  void finish(const std::string& sceneName, double framesPerSecond, int frames,
              std::FILE* report);

 private:
  const LoadedScene& loaded_;
  std::filesystem::path directory_;
  engine::render::OsmesaRenderer renderer_;
  engine::render::RenderScene view_;
  std::vector<cloth::Vector3> bodyColours_;
};

}  // namespace largesteps::tools
